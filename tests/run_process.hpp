// Runs a command-line program as a process for the tests: exit code, stdout and stderr.
#pragma once

#include "temp_dir.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>

namespace test {

struct Run {
    int exit_code;
    std::string out, err;
};

inline std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// program is quoted; args are passed to the shell as written (quote paths in them).
inline Run run_process(const TempDir& dir, const std::string& program, const std::string& args) {
    const std::string out = dir / "stdout.txt", err = dir / "stderr.txt";
    const int status = std::system(("'" + program + "' " + args + " >'" + out + "' 2>'" + err + "'").c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

}  // namespace test
