// Runs the Khronos glTF validator (the npm package gltf-validator, pinned in package.json) over
// the files named on the command line. Prints every error and warning; exits 1 if any file has
// an error, 0 otherwise. External resources resolve only inside the file's own folder.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validate(file) {
  const folder = path.dirname(path.resolve(file));
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 0,  // no limit
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      const target = path.resolve(folder, decodeURIComponent(uri));
      if (!target.startsWith(folder + path.sep)) return reject(new Error(`${uri} is outside ${folder}`));
      fs.readFile(target, (err, data) => (err ? reject(err) : resolve(new Uint8Array(data))));
    }),
  });
  const issues = report.issues;
  for (const m of issues.messages) {
    if (m.severity > 1) continue;  // 0 error, 1 warning, 2 info, 3 hint
    console.log(`${file}: ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer || '/'}: ${m.message}`);
  }
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos, ` +
              `${issues.numHints} hints (glTF validator ${report.validatorVersion})`);
  return issues.numErrors;
}

(async () => {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error('usage: node validate.js FILE.gltf|.glb...');
    process.exit(2);
  }
  let failed = 0;
  for (const file of files) {
    try {
      if (await validate(file) > 0) ++failed;
    } catch (e) {
      console.log(`${file}: could not be validated: ${e.message || e}`);
      ++failed;
    }
  }
  process.exit(failed > 0 ? 1 : 0);
})();
