#include "ShaderProgram.h"

#include <glad/gl.h>

#include <fstream>
#include <sstream>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#ifndef SPHSIM_SHADER_DIR
#define SPHSIM_SHADER_DIR "shaders"
#endif

namespace sph::render {

namespace fs = std::filesystem;

fs::path defaultShaderDir() { return fs::path(SPHSIM_SHADER_DIR); }

namespace {

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ShaderError("cannot read shader " + path.string());
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::string infoLog(GLuint object, bool isProgram) {
    GLint length = 0;
    if (isProgram)
        glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
    else
        glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
    if (isProgram)
        glGetProgramInfoLog(object, length, nullptr, log.data());
    else
        glGetShaderInfoLog(object, length, nullptr, log.data());
    std::string text(log.data());
    while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
    return text;
}

GLuint compile(GLenum stage, const fs::path& path) {
    const std::string source = readFile(path);
    const GLuint shader = glCreateShader(stage);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = infoLog(shader, false);
        glDeleteShader(shader);
        throw ShaderError(path.string() + ": compile error:\n" + log);
    }
    return shader;
}

fs::file_time_type modified(const fs::path& path) {
    std::error_code ec;
    const auto time = fs::last_write_time(path, ec);
    return ec ? fs::file_time_type{} : time;  // a file being replaced may vanish briefly
}

}  // namespace

ShaderProgram::ShaderProgram(fs::path dir, std::string vertexFile, std::string fragmentFile)
    : dir_(std::move(dir)), vertexFile_(std::move(vertexFile)), fragmentFile_(std::move(fragmentFile)) {
    recordTimes();
    program_ = build();
}

ShaderProgram::~ShaderProgram() {
    if (program_) glDeleteProgram(program_);
}

GLuint ShaderProgram::build() const {
    const GLuint vs = compile(GL_VERTEX_SHADER, dir_ / vertexFile_);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, dir_ / fragmentFile_);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    const GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    // The program keeps what it needs; the shader objects are no longer wanted.
    glDetachShader(program, vs);
    glDetachShader(program, fs);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        const std::string log = infoLog(program, true);
        glDeleteProgram(program);
        throw ShaderError((dir_ / vertexFile_).string() + " + " + (dir_ / fragmentFile_).string() +
                          ": link error:\n" + log);
    }
    return program;
}

void ShaderProgram::recordTimes() {
    vertexTime_ = modified(dir_ / vertexFile_);
    fragmentTime_ = modified(dir_ / fragmentFile_);
}

bool ShaderProgram::reloadIfChanged() {
    if (modified(dir_ / vertexFile_) == vertexTime_ && modified(dir_ / fragmentFile_) == fragmentTime_)
        return false;
    return reload();
}

bool ShaderProgram::reload() {
    recordTimes();
    try {
        const GLuint fresh = build();
        // GL defers deleting a program that is still in use; callers use() before drawing.
        glDeleteProgram(program_);
        program_ = fresh;
        error_.clear();
        return true;
    } catch (const ShaderError& e) {
        error_ = e.what();
        return false;
    }
}

void ShaderProgram::use() const { glUseProgram(program_); }

int ShaderProgram::uniformLocation(const char* name) const { return glGetUniformLocation(program_, name); }

void ShaderProgram::set(const char* name, int value) const { glUniform1i(uniformLocation(name), value); }
void ShaderProgram::set(const char* name, float value) const { glUniform1f(uniformLocation(name), value); }
void ShaderProgram::set(const char* name, const glm::vec2& value) const {
    glUniform2fv(uniformLocation(name), 1, glm::value_ptr(value));
}
void ShaderProgram::set(const char* name, const glm::vec3& value) const {
    glUniform3fv(uniformLocation(name), 1, glm::value_ptr(value));
}
void ShaderProgram::set(const char* name, const glm::vec4& value) const {
    glUniform4fv(uniformLocation(name), 1, glm::value_ptr(value));
}
void ShaderProgram::set(const char* name, const glm::mat4& value) const {
    glUniformMatrix4fv(uniformLocation(name), 1, GL_FALSE, glm::value_ptr(value));
}

}  // namespace sph::render
