// The one exception type of the scene layer: a message tied to a place in a scene file.
// Everything that goes wrong while loading a scene (syntax, runtime error, a bad key or value,
// a bad --set) and every failure of a motion function during the run becomes a ScriptError,
// so the command line and the GUI can show "file:line: message" and the editor can jump there.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace sph::script {

class ScriptError : public std::runtime_error {
public:
    // line 0: the message concerns the file as a whole (or the command line), not one line.
    // file "": the message has no place at all.
    ScriptError(std::string file, int line, std::string message)
        : std::runtime_error(format(file, line, message)),
          file_(std::move(file)), line_(line), message_(std::move(message)) {}

    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& message() const { return message_; }  // without the "file:line: " prefix

    // For a scene that failed to load: the files it had read (the scene and its includes), so
    // the watcher can reload it once the mistake is fixed. Empty for other errors.
    const std::vector<std::string>& files() const { return files_; }
    void setFiles(std::vector<std::string> files) { files_ = std::move(files); }

    static std::string format(const std::string& file, int line, const std::string& message) {
        if (file.empty()) return message;
        if (line <= 0) return file + ": " + message;
        return file + ":" + std::to_string(line) + ": " + message;
    }

private:
    std::string file_;
    int line_;
    std::string message_;
    std::vector<std::string> files_;
};

}  // namespace sph::script
