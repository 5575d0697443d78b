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
    // Files in the folder whose names start with `name`: a writer's leftovers (its temporary is
    // name + ".tmp-...") after a run that should have left none, or only `name` itself.
    std::size_t entries_starting(const std::string& name) const {
        std::size_t n = 0;
        for (const auto& e : std::filesystem::directory_iterator(path)) n += e.path().filename().string().rfind(name, 0) == 0;
        return n;
    }
};

}  // namespace test
