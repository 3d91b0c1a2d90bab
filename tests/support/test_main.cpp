// main() of every test binary: the environment every test relies on, set here rather than through
// ctest so a test binary run by hand behaves the same. Vulkan runs with validation on (any error
// fails the test, see vk::Context), and the loader gets a private runtime directory.
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

int main(int argc, char** argv) {
    setenv("LUZ_VALIDATION", "1", 1);
    if (!std::getenv("XDG_RUNTIME_DIR")) {
        const auto dir = std::filesystem::path(LUZ_TEST_TMP_DIR) / "xdg";
        std::filesystem::create_directories(dir);
        std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
        setenv("XDG_RUNTIME_DIR", dir.c_str(), 1);
    }
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
