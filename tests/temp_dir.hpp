// A scratch folder for tests that write files (removed again at the end of the test case).
#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace test {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        std::random_device rd;
        path = std::filesystem::temp_directory_path() / ("tspace_test_" + std::to_string(rd()) + std::to_string(rd()));
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string file(const std::string& name, const std::string& contents) const {
        const std::string p = (path / name).string();
        std::ofstream(p, std::ios::binary) << contents;
        return p;
    }
    std::string operator/(const std::string& name) const { return (path / name).string(); }
};

}  // namespace test
