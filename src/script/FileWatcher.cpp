#include "FileWatcher.h"

#include <sys/stat.h>

#include <algorithm>

namespace sph::script {

FileWatcher::FileWatcher(std::chrono::milliseconds interval) : interval_(interval) {}

FileWatcher::~FileWatcher() { stop(); }

FileWatcher::Stamp FileWatcher::stampOf(const std::string& path) {
    Stamp s;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return s;
    s.exists = true;
    s.mtimeNs = std::int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
    s.ctimeNs = std::int64_t(st.st_ctim.tv_sec) * 1'000'000'000 + st.st_ctim.tv_nsec;
    s.size = st.st_size;
    s.inode = st.st_ino;
    s.device = st.st_dev;
    return s;
}

void FileWatcher::start(std::vector<std::string> files) {
    std::lock_guard control(controlMutex_);
    stopLocked();
    {
        std::lock_guard lock(mutex_);
        watched_.clear();
        setFilesLocked(std::move(files));
        stopRequested_ = false;
    }
    thread_ = std::thread([this] { run(); });
    running_ = true;
}

void FileWatcher::stop() {
    std::lock_guard control(controlMutex_);
    stopLocked();
}

void FileWatcher::stopLocked() {
    {
        std::lock_guard lock(mutex_);
        stopRequested_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
    running_ = false;
}

bool FileWatcher::running() const { return running_; }

void FileWatcher::setFiles(std::vector<std::string> files) {
    std::lock_guard lock(mutex_);
    setFilesLocked(std::move(files));
}

void FileWatcher::setFilesLocked(std::vector<std::string> files) {
    std::vector<Watched> next;
    for (auto& path : files) {
        if (std::any_of(next.begin(), next.end(), [&](const Watched& w) { return w.path == path; }))
            continue;
        auto old = std::find_if(watched_.begin(), watched_.end(),
                                [&](const Watched& w) { return w.path == path; });
        if (old != watched_.end()) {
            next.push_back(*old);
        } else {
            Watched w;
            w.path = std::move(path);
            w.reported = stampOf(w.path);
            next.push_back(std::move(w));
        }
    }
    watched_ = std::move(next);
}

std::vector<std::string> FileWatcher::files() const {
    std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    for (const auto& w : watched_) out.push_back(w.path);
    return out;
}

bool FileWatcher::takeChange() { return changed_.exchange(false); }

void FileWatcher::run() {
    std::unique_lock lock(mutex_);
    while (!stopRequested_) {
        wake_.wait_for(lock, interval_, [this] { return stopRequested_; });
        if (stopRequested_) break;
        poll();
    }
}

void FileWatcher::poll() {
    // Called with mutex_ held; stat() of a few files is quick.
    for (auto& w : watched_) {
        const Stamp now = stampOf(w.path);
        if (now == w.reported) {
            w.hasPending = false;  // changed and changed back (or a touch undone): nothing to do
        } else if (w.hasPending && now == w.pending) {
            w.reported = now;
            w.hasPending = false;
            changed_ = true;
        } else {
            w.pending = now;
            w.hasPending = true;
        }
    }
}

}  // namespace sph::script
