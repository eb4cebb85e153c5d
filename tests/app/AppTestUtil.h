// Helpers of the application tests: temporary folders, files, scenes, and the sphsim program
// run in the background while a test edits its scene.
#pragma once

#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace apptest {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

inline fs::path sourceDir() { return SPHSIM_SOURCE_DIR; }
inline fs::path testScene(const char* name) { return sourceDir() / "tests/app/scenes" / name; }

// A fresh folder under the system's temporary directory, removed by the destructor.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        static std::atomic<int> counter{0};
        path = fs::temp_directory_path() /
               ("sphsim-app-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
};

inline std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

inline void writeFile(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
    REQUIRE(out.good());
}

// Saves the way many editors do: write a new file beside the old one, then rename it over.
inline void renameSave(const fs::path& p, const std::string& text) {
    const fs::path tmp = p.string() + ".swp~";
    writeFile(tmp, text);
    fs::rename(tmp, p);
}

inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    REQUIRE_MESSAGE(at != std::string::npos, "'" << from << "' is not in the scene");
    return text.replace(at, from.size(), to);
}

// Polls until pred() holds or timeout passes; returns pred()'s last answer.
inline bool waitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                      std::chrono::milliseconds every = std::chrono::milliseconds(10)) {
    const auto end = Clock::now() + timeout;
    while (!pred()) {
        if (Clock::now() > end) return pred();
        std::this_thread::sleep_for(every);
    }
    return true;
}

// sphsim running in the background with stdout and stderr going to files.
class Process {
public:
    Process(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
        std::vector<std::string> all{SPHSIM_BINARY};
        all.insert(all.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& a : all) argv.push_back(a.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        REQUIRE_MESSAGE(rc == 0, "cannot start " << argv[0]);
    }
    ~Process() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            int status = 0;
            ::waitpid(pid_, &status, 0);
        }
    }
    bool running() {
        if (pid_ <= 0) return false;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            return false;
        }
        return true;
    }
    // The exit code, or -1 if it did not end in time (it is then killed).
    int wait(std::chrono::milliseconds timeout) {
        waitUntil([&] { return !running(); }, timeout, std::chrono::milliseconds(20));
        if (running()) {
            ::kill(pid_, SIGKILL);
            int status = 0;
            ::waitpid(pid_, &status, 0);
            pid_ = -1;
            return -1;
        }
        return code_;
    }

private:
    pid_t pid_ = -1;
    int code_ = -1;
};


// A shell command's exit code (-1 if it did not exit) and what it printed on stdout.
struct CommandOutput {
    int code;
    std::string output;
};
inline CommandOutput runCommand(const std::string& cmd) {
    CommandOutput r{-1, {}};
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

// Rows of a CSV file (header first), split at commas; a partly written last line is dropped.
inline std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
    std::vector<std::vector<std::string>> rows;
    const std::string text = readFile(p);
    std::size_t start = 0;
    while (true) {
        const auto nl = text.find('\n', start);
        if (nl == std::string::npos) break;
        std::vector<std::string> row;
        std::stringstream line(text.substr(start, nl - start));
        std::string cell;
        while (std::getline(line, cell, ',')) row.push_back(cell);
        rows.push_back(std::move(row));
        start = nl + 1;
    }
    return rows;
}

inline int column(const std::vector<std::string>& header, const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return static_cast<int>(i);
    FAIL("no column " << name);
    return -1;
}

}  // namespace apptest
