// GPU hemicube form factors for progressive shooting: the shooters' rows made on the device on
// demand (one hemicube per shot, RowSource) or all at once into the device row cache.
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include <cmath>

#include "core/error.h"
#include "core/strings.h"
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"
#include "shared/progressive_gpu.h"
#include "shared/solver_gpu.h"
#include "spirv/hemicube_cache_comp.h"
#include "spirv/hemicube_shooter_comp.h"
#include "vk/check.h"
#include "vk/compute.h"
#include "vk/context.h"

namespace luz {

namespace sh = luz::shared;

RowSource HemicubeGpu::shooterRowSource(uint64_t cacheBytes) { return makeShooterSource(uint32_t(mesh_.size()), cacheBytes); }

RowSource HemicubeGpu::shooterRowSource(const PatchMesh& shooters, std::span<const uint32_t> first, uint64_t cacheBytes) {
    if (first.size() != shooters.size() + 1 || first.back() != mesh_.size())
        throw Error(strf("hemicube (GPU): %zu element ranges for %zu shooters over %zu items", first.size(),
                         shooters.size(), mesh_.size()));
    // Each shooter's frame, with its own elements [first[p], first[p + 1]) not drawn (HemicubeView).
    std::vector<sh::HemicubePatch> frames(std::max<size_t>(1, shooters.size()));
    for (size_t p = 0; p < shooters.size(); ++p) {
        frames[p].normal = glm::vec4(shooters.patches[p].normal, 0.0f);
        frames[p].centre = glm::vec4(shooters.patches[p].centre, 1.0f);
        frames[p].info = glm::uvec4(shooters.patches[p].cornerCount, uint32_t(p), first[p], first[p + 1] - first[p]);
    }
    patchFrames_ = vk::Buffer::hostVisible(context_, frames.size() * sizeof(sh::HemicubePatch), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    patchFrames_.upload(std::span<const sh::HemicubePatch>(frames));
    return makeShooterSource(uint32_t(shooters.size()), cacheBytes);
}

uint64_t HemicubeGpu::shooterHemicubes() {
    if (!useCache_ || !cached_.handle()) return 0;
    if (allCached_) return filled_;
    std::vector<uint32_t> flags(shooterCount_);
    vk::readBack(context_, cached_, flags.data(), flags.size() * sizeof(uint32_t));
    return uint64_t(std::count(flags.begin(), flags.end(), 1u));
}

std::vector<double> HemicubeGpu::cachedRowSums() {
    if (!allCached_) throw Error("hemicube (GPU): row sums without every row in the cache");
    const size_t n = mesh_.size();
    std::vector<uint32_t> rows(size_t(shooterCount_) * n);
    if (!rows.empty()) vk::readBack(context_, rowCache_, rows.data(), rows.size() * sizeof(uint32_t));
    std::vector<double> sums(shooterCount_, 0.0);
    for (size_t p = 0; p < shooterCount_; ++p) {
        uint64_t fixed = 0;  // exact: n entries of at most 2^31 each
        for (size_t j = 0; j < n; ++j) fixed += rows[p * n + j];
        sums[p] = double(fixed) * rowUnit();
    }
    return sums;
}

RowSource HemicubeGpu::makeShooterSource(uint32_t shooters, uint64_t cacheBytes) {
    if (!visibility_ && !context_.report().fragmentStoresAndAtomics)
        throw Error("progressive refinement on " + context_.report().name +
                    " needs fragmentStoresAndAtomics for hemicube visibility; use --device cpu");
    const uint64_t n = std::max<size_t>(1, mesh_.size());
    shooterCount_ = std::max(shooters, 1u);
    allCached_ = false;
    filled_ = 0;
    const uint64_t cells = uint64_t(shooterCount_) * n;  // shooters x items
    // Rows and coverage, and with mirrors and glass each row's specular part: a shot takes its
    // direct part from closed forms and its specular part by reciprocity (shooting.h,
    // addSpecularShots; RowSource::specularParts).
    useCache_ = cacheBytesPerEntry() * cells <= cacheBytes;
    const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT;  // src: cachedRowSums reads the rows back
    cached_ = vk::deviceBuffer(context_, uint64_t(shooterCount_) * sizeof(uint32_t));
    indirect_ = vk::Buffer(context_, 3 * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT,
                           VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    rowCache_ = vk::Buffer(context_, useCache_ ? 4 * cells : 16, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    coverageCache_ = vk::Buffer(context_, useCache_ ? 4 * cells : 16, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    throughCache_ = vk::Buffer(context_, useCache_ && specular_ ? 4 * cells : 16, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    channelCache_ = vk::Buffer(context_, useCache_ && channels_ == 3 ? 12 * cells : 16, usage,
                               VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    shooterKernel_.reset();
    cacheKernel_.reset();
    RowSource source;
    source.receiverFactors = false;
    source.record = [this](VkCommandBuffer cmd, const vk::Buffer& state, const vk::Buffer& row, const vk::Buffer& coverage) {
        recordShooter(cmd, state, row, coverage);
    };
    source.allRows = [this] { return cachedRows(); };
    source.allCoverage = [this] { return cachedCoverage(); };
    source.specularParts = specular_ != nullptr;
    source.allThrough = [this] { return cachedThrough(); };
    source.channels = channels_;
    source.allChannelThrough = [this] { return cachedChannelThrough(); };
    source.shotThrough = [this] { return shotThrough(); };
    source.shotChannelThrough = [this] { return shotChannelThrough(); };
    source.rowUnit = float(rowUnit());
    source.specularCap = specular_ ? float(specular_->rowBound()) : 1.0f;
    return source;
}

void HemicubeGpu::recordShooter(VkCommandBuffer cmd, const vk::Buffer& state, const vk::Buffer& row,
                                const vk::Buffer& coverage) {
    const uint32_t patchCount = uint32_t(mesh_.size());
    if (!shooterKernel_ || shooterState_ != state.handle()) {
        shooterKernel_ = std::make_unique<vk::ComputeKernel>(context_, spirv_hemicube_shooter_comp, 6,
                                                             uint32_t(sizeof(sh::HemicubeShooterPush)), 1);
        shooterSet_ = shooterKernel_->makeSet({&patchFrames_, &frames_, &state, &cached_, &indirect_, &draws_});
        shooterState_ = state.handle();
    }
    if (!cacheKernel_ || cacheRow_ != row.handle()) {
        cacheKernel_ = std::make_unique<vk::ComputeKernel>(context_, spirv_hemicube_cache_comp, 7,
                                                           uint32_t(sizeof(sh::HemicubeShooterPush)), 1);
        cacheSet_ = cacheKernel_->makeSet({&frames_, &rows_, &coverage_, &rowCache_, &coverageCache_, &row, &coverage});
        cacheRow_ = row.handle();
    }
    // The frame of the shooter the GPU chose (the previous shot's setup has read the old one, and
    // its raster and dispatches the old draws and dispatch sizes).
    vk::computeBarrier(cmd);
    vk::bufferBarrier(cmd, draws_.handle(), VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    vk::bufferBarrier(cmd, indirect_.handle(), VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    const sh::HemicubeShooterPush push{eyeOffset_, patchCount, useCache_ ? 1u : 0u, settings_.resolution, polygonCount_,
                                       shooterCount_, 0, 0};
    shooterKernel_->dispatch(cmd, shooterSet_, &push, 1);
    vk::bufferBarrier(cmd, frames_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    vk::bufferBarrier(cmd, indirect_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
    vk::bufferBarrier(cmd, draws_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    // Coverage starts at zero; the raster pass's fragments add to it.
    vk::bufferBarrier(cmd, coverage_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_WRITE_BIT);
    if (!allCached_) {  // else every shooter's row is in the cache (fillShooterCache): nothing to draw
        vkCmdFillBuffer(cmd, coverage_.handle(), 0, std::max<VkDeviceSize>(16, VkDeviceSize(patchCount) * sizeof(uint32_t)), 0);
        vk::bufferBarrier(cmd, coverage_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        recordPasses(cmd, 1, true, false, &indirect_);
    }
    // Rows (reduction: compute) and coverage (fragments) into the cache and the solver's buffers.
    vk::bufferBarrier(cmd, coverage_.handle(), VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    vk::computeBarrier(cmd);
    cacheKernel_->dispatch(cmd, cacheSet_, &push, (patchCount + sh::kDistributeWorkgroupSize - 1) / sh::kDistributeWorkgroupSize);
}

bool HemicubeGpu::fillShooterCache(std::span<const uint32_t> shooters) {
    if (!useCache_ || !patchFrames_.handle()) return false;
    const size_t n = mesh_.size();
    const auto* frames = static_cast<const sh::HemicubePatch*>(patchFrames_.mapped());
    std::vector<HemicubeView> views;
    std::vector<uint32_t> flags(shooterCount_, 0u);
    for (const uint32_t p : shooters) {
        if (p >= shooterCount_) throw Error(strf("hemicube (GPU): shooter %u of %u", p, shooterCount_));
        const sh::HemicubePatch& f = frames[p];
        views.push_back({glm::vec3(f.centre), glm::vec3(f.normal), p, f.info.z, std::max(f.info.w, 1u)});
        flags[p] = 1u;
    }
    const VkDeviceSize rowBytes = VkDeviceSize(n) * sizeof(uint32_t);
    for (size_t done = 0; done < views.size();) {
        const uint32_t count = uint32_t(std::min<size_t>(batch_, views.size() - done));
        writeFrames(std::span<const HemicubeView>(views).subspan(done, count));
        std::vector<VkBufferCopy> copies(count);
        for (uint32_t h = 0; h < count; ++h) copies[h] = {h * rowBytes, views[done + h].rotationSeed * rowBytes, rowBytes};
        context_.submitAndWait("hemicubes of the shooters", [&](VkCommandBuffer cmd) {
            recordCoveredPasses(cmd, count);
            vkCmdCopyBuffer(cmd, rows_.handle(), rowCache_.handle(), count, copies.data());
            vkCmdCopyBuffer(cmd, coverage_.handle(), coverageCache_.handle(), count, copies.data());
            if (specular_) vkCmdCopyBuffer(cmd, through_.handle(), throughCache_.handle(), count, copies.data());
            if (channels_ == 3) {  // plane c of the batch (c count + h) to plane c of the cache (c shooters + p)
                std::vector<VkBufferCopy> planes;
                for (uint32_t c = 0; c < 3; ++c)
                    for (uint32_t h = 0; h < count; ++h)
                        planes.push_back({(c * count + h) * rowBytes,
                                          (VkDeviceSize(c) * shooterCount_ + views[done + h].rotationSeed) * rowBytes,
                                          rowBytes});
                vkCmdCopyBuffer(cmd, channelThrough_.handle(), channelCache_.handle(), uint32_t(planes.size()),
                                planes.data());
            }
            recordBackViewCopy(cmd, count);
            vk::computeBarrier(cmd);
        });
        ++submissions_;
        for (uint32_t h = 0; h < count; ++h)
            if (views[done + h].rotationSeed < backView_.size()) readTail(h, count, views[done + h].rotationSeed);
        addStageTimes();
        done += count;
    }
    cached_ = vk::deviceBufferWith(context_, flags.data(), flags.size() * sizeof(uint32_t));
    shooterKernel_.reset();  // its set bound the old flags
    allCached_ = true;
    filled_ = views.size();
    return true;
}

}  // namespace luz
