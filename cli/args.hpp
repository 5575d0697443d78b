// tspace CLI: command-line parsing (separate so tests and the fuzzer can drive it without a process).
#pragma once

#include <tspace/mesh.hpp>

#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace tspace_cli {

struct CliError {
    int code;
    std::string message;
};

struct Args {
    std::string command, input, output;
    tspace::Options options;
    bool time = false;
    bool keep_quads = false;
    unsigned threads = 1;  // mikktspace's parallel path (generate_mikktspace_corners); the others run on one
};

// A whole number in [lo, hi] written as plain decimal digits, or false.
inline bool parse_count(const std::string& s, unsigned lo, unsigned hi, unsigned& out) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    const unsigned long v = std::stoul(s);
    if (v < lo || v > hi) return false;
    out = unsigned(v);
    return true;
}

// The value options of one command line, each taken once: a second one is refused rather than the last
// winning silently, since in `--method fast ... --method mikktspace` one of the two is a mistake and which one
// is not ours to guess.
class OptionsGiven {
public:
    // The value after the option at args[i] (named `flag` in messages and when given twice); i moves onto it.
    std::string value(const std::vector<std::string>& args, std::size_t& i, const std::string& flag) {
        if (i + 1 >= args.size()) throw CliError{2, flag + " needs a value"};
        const std::string& v = args[i + 1];
        for (const auto& [f, first] : given_)
            if (f == flag) throw CliError{2, f + " given twice ('" + first + "', then '" + v + "')"};
        given_.emplace_back(flag, v);
        return args[++i];
    }
    bool has(const std::string& flag) const {
        for (const auto& g : given_)
            if (g.first == flag) return true;
        return false;
    }

private:
    std::vector<std::pair<std::string, std::string>> given_;  // (flag, its value)
};

// The output path checks made before any work (parse_args only parses, for the fuzzer): a directory cannot
// be written over, and unless in_place is allowed, an output naming the input's file (by file identity, so
// ./a.obj is a.obj) would destroy the mesh or picture the user still needs. Nothing is written either way.
inline void check_output_path(const std::string& input, const std::string& output, bool in_place) {
    std::error_code ec;
    if (std::filesystem::is_directory(output, ec)) throw CliError{1, output + ": is a directory (give a file name)"};
    if (!in_place && std::filesystem::equivalent(input, output, ec))
        throw CliError{2, output + ": is the input file" + (output == input ? std::string() : " (" + input + ")") + " and would be overwritten"};
}

inline Args parse_args(int argc, const char* const* argv) {
    Args a;
    if (argc < 2) throw CliError{2, "missing command (tangents, inspect or normalmap); see tspace --help"};
    a.command = argv[1];
    if (a.command != "tangents" && a.command != "inspect")
        throw CliError{2, "unknown command '" + a.command + "'; see tspace --help"};
    const std::vector<std::string> args(argv + 2, argv + argc);
    OptionsGiven given;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        auto value = [&](const char* flag) { return given.value(args, i, flag); };
        if (arg.empty()) throw CliError{2, "an empty argument (a file name that came out empty?)"};
        if (arg == "-o" || arg == "--output") {
            a.output = value("-o");
            if (a.output.empty()) throw CliError{2, "-o: an empty file name"};
        } else if (arg == "--method") {
            const std::string m = value("--method");
            if (!tspace::parse_method(m, a.options.method))
                throw CliError{2, "unknown method '" + m + "' (flat, fast, quality, mikktspace)"};
        } else if (arg == "--weighting") {
            const std::string w = value("--weighting");
            if (!tspace::parse_weighting(w, a.options.weighting)) throw CliError{2, "unknown weighting '" + w + "' (none, area, angle, angle_area)"};
        } else if (arg == "--threads") {
            const std::string n = value("--threads");
            if (!parse_count(n, 1, tspace::kMikkMaxThreads, a.threads))
                throw CliError{2, "--threads '" + n + "': a whole number from 1 to " + std::to_string(tspace::kMikkMaxThreads)};
        } else if (arg == "--time") a.time = true;
        else if (arg == "--keep-quads") a.keep_quads = true;
        else if (arg.size() > 1 && arg[0] == '-') throw CliError{2, "unknown option '" + arg + "'"};
        else if (a.input.empty()) a.input = arg;  // ("-": the OBJ on standard input)
        else throw CliError{2, "unexpected argument '" + arg + "'"};
    }
    if (a.input.empty()) throw CliError{2, a.command + ": missing input file"};
    if (a.command == "tangents" && a.output.empty()) throw CliError{2, "tangents: missing -o OUT.txt"};
    if (a.command == "inspect" && !a.output.empty()) throw CliError{2, "inspect: takes no -o"};
    if (a.keep_quads && a.options.method != tspace::Method::mikktspace)
        throw CliError{2, "--keep-quads needs --method mikktspace (the other methods take triangles)"};
    if (a.threads > 1 && a.options.method != tspace::Method::mikktspace)
        throw CliError{2, "--threads needs --method mikktspace (the other methods run on one thread)"};
    // Silently ignored, a weighting would look like a choice that was made.
    if (a.options.weighting != tspace::Weighting::automatic && a.options.method != tspace::Method::fast &&
        a.options.method != tspace::Method::quality)
        throw CliError{2, std::string("--weighting applies to fast and quality (") +
                              (a.options.method == tspace::Method::flat ? "flat is one frame per face" : "mikktspace weights by angle, as the reference") + ")"};
    return a;
}

}  // namespace tspace_cli
