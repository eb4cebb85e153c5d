// Notices when any of a list of files is saved, so the scene can be reloaded while it runs.
//
// A background thread polls stat() of each path (modification time in ns, size, inode) about
// every 100 ms. Watching the path rather than an open file catches editors that save by writing
// a new file and renaming it over the old one, and polling needs nothing platform-specific. A
// change is reported only once the stat has stayed the same for two polls in a row, so a file
// still being written is not read half-done; a save is reported within about 0.3 s.
// Thread-safe: every member may be called from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sph::script {

class FileWatcher {
public:
    explicit FileWatcher(std::chrono::milliseconds interval = std::chrono::milliseconds(100));
    ~FileWatcher();  // stops the thread
    FileWatcher(const FileWatcher&) = delete;
    FileWatcher& operator=(const FileWatcher&) = delete;

    // Starts watching (or restarts with new files). The files' current state is the baseline,
    // taken before start() returns, so a save right after it is noticed.
    void start(std::vector<std::string> files);
    void stop();  // joins the thread; takeChange() still reports a change seen before
    bool running() const;

    // Replaces the watched files (after a reload found other includes). Files watched before
    // keep their baseline, so a save between the reload and this call is not lost.
    void setFiles(std::vector<std::string> files);
    std::vector<std::string> files() const;

    // True once per detected change (any number of saves since the last call count as one).
    bool takeChange();

private:
    struct Stamp {
        bool exists = false;
        std::int64_t mtimeNs = 0, ctimeNs = 0;
        std::int64_t size = 0;
        std::uint64_t inode = 0, device = 0;
        bool operator==(const Stamp&) const = default;
    };
    struct Watched {
        std::string path;
        Stamp reported;  // the state last reported (or the baseline)
        Stamp pending;   // a differing state seen at the last poll, waiting to be stable
        bool hasPending = false;
    };

    static Stamp stampOf(const std::string& path);
    void stopLocked();
    void setFilesLocked(std::vector<std::string> files);
    void run();
    void poll();

    const std::chrono::milliseconds interval_;
    std::mutex controlMutex_;  // serialises start() and stop(), which own thread_
    mutable std::mutex mutex_;  // the watched files and stopRequested_
    std::condition_variable wake_;
    std::vector<Watched> watched_;
    bool stopRequested_ = false;
    std::thread thread_;
    std::atomic<bool> running_{false};
    std::atomic<bool> changed_{false};
};

}  // namespace sph::script
