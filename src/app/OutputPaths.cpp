#include "OutputPaths.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace sph::app {

namespace fs = std::filesystem;

// Whether a file can be created in folder (creating the folder first if needed); why not.
std::optional<std::string> writableFolder(const fs::path& folder) {
    std::error_code ec;
    const fs::path dir = folder.empty() ? fs::path(".") : folder;
    fs::create_directories(dir, ec);
    if (ec) return "cannot create the folder: " + ec.message();
    if (!fs::is_directory(dir, ec)) return "it is not a folder";
    const fs::path probe = dir / (".sphsim-write-test-" + std::to_string(::getpid()));
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) return std::string("cannot create files in it: ") + std::strerror(errno);
    ::close(fd);
    ::unlink(probe.c_str());
    return std::nullopt;
}

// Whether path is one of the scene's files (the scene or an include).
bool isSceneFile(const fs::path& path, const std::vector<std::string>& sceneFiles) {
    std::error_code ec;
    for (const std::string& f : sceneFiles)
        if (fs::equivalent(path, f, ec)) return true;
    return false;
}

// An output file: not a folder, not a scene file, and its folder can take it; why not.
std::optional<std::string> outputFileProblem(const fs::path& path, const std::vector<std::string>& sceneFiles) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return std::string("it is a folder");
    if (isSceneFile(path, sceneFiles)) return std::string("it is the scene file or a file the scene includes; refusing to overwrite it");
    if (auto why = writableFolder(path.parent_path())) return "its folder " + path.parent_path().string() + ": " + *why;
    return std::nullopt;
}

}  // namespace sph::app
