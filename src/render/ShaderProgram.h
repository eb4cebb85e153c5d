// A GLSL program built from a vertex and a fragment shader file, rebuilt when the files
// change so shaders can be edited while the program runs.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include <glm/glm.hpp>

namespace sph::render {

// The shader directory of the source tree, used when the application names none.
std::filesystem::path defaultShaderDir();

// A shader that does not compile or link; what() names the file(s) and holds the driver's log.
class ShaderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class ShaderProgram {
public:
    // Compiles dir/vertexFile and dir/fragmentFile and links them. The GL context must be
    // current. Throws ShaderError when a file is missing or does not compile or link.
    ShaderProgram(std::filesystem::path dir, std::string vertexFile, std::string fragmentFile);
    ~ShaderProgram();
    ShaderProgram(const ShaderProgram&) = delete;
    ShaderProgram& operator=(const ShaderProgram&) = delete;

    // If either file's modification time changed since the last build, rebuilds. On success
    // the new program replaces the old one and true is returned; on failure the old program
    // stays in use, lastError() says why, and the build is not retried until a file changes
    // again.
    bool reloadIfChanged();

    // Rebuilds unconditionally, with the same rules as reloadIfChanged().
    bool reload();

    unsigned int id() const { return program_; }
    void use() const;

    // Empty after a successful build; the last failure's message otherwise.
    const std::string& lastError() const { return error_; }
    std::string name() const { return vertexFile_ + "+" + fragmentFile_; }

    // Uniform setters for the program in use(); unknown names are ignored, as GL does, so a
    // shader may drop a uniform while being edited.
    int uniformLocation(const char* name) const;
    void set(const char* name, int value) const;
    void set(const char* name, float value) const;
    void set(const char* name, const glm::vec2& value) const;
    void set(const char* name, const glm::vec3& value) const;
    void set(const char* name, const glm::vec4& value) const;
    void set(const char* name, const glm::mat4& value) const;

private:
    unsigned int build() const;  // throws ShaderError
    void recordTimes();

    std::filesystem::path dir_;
    std::string vertexFile_, fragmentFile_;
    std::filesystem::file_time_type vertexTime_{}, fragmentTime_{};
    unsigned int program_ = 0;
    std::string error_;
};

}  // namespace sph::render
