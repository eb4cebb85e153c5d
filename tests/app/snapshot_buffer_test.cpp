// The triple buffer between the simulation and render threads: newest frame wins, no torn
// frames, and neither side waits for the other.
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "SnapshotBuffer.h"

using sph::app::SnapshotBuffer;
using sph::app::TripleBuffer;

TEST_CASE("the triple buffer hands the reader the newest published frame, once") {
    TripleBuffer<int> buffer;
    CHECK_FALSE(buffer.acquire());
    buffer.back() = 1;
    buffer.publish();
    buffer.back() = 2;
    buffer.publish();  // replaces 1, which the reader never took
    CHECK(buffer.hasFresh());
    REQUIRE(buffer.acquire());
    CHECK(buffer.front() == 2);
    CHECK_FALSE(buffer.acquire());  // nothing new: the reader keeps showing 2
    CHECK(buffer.front() == 2);
    buffer.back() = 3;
    buffer.publish();
    REQUIRE(buffer.acquire());
    CHECK(buffer.front() == 3);
}

TEST_CASE("a reader holding its frame does not stop the writer, and its frame stays intact") {
    TripleBuffer<std::vector<int>> buffer;
    buffer.back().assign(100, 7);
    buffer.publish();
    REQUIRE(buffer.acquire());
    const std::vector<int>& held = buffer.front();
    for (int i = 0; i < 1000; ++i) {  // the writer keeps publishing into the other two slots
        buffer.back().assign(100, i);
        buffer.publish();
    }
    for (int v : held) CHECK(v == 7);
    REQUIRE(buffer.acquire());
    CHECK(buffer.front().front() == 999);
}

TEST_CASE("snapshots exchanged by two threads under stress are never torn and arrive in order") {
    SnapshotBuffer buffer;
    constexpr std::uint64_t kFrames = 20000;
    constexpr std::size_t kParticles = 2048;
    std::atomic<bool> done{false};

    std::thread writer([&] {
        for (std::uint64_t serial = 1; serial <= kFrames; ++serial) {
            sph::Snapshot& s = buffer.back();
            s.serial = serial;
            s.position.assign(kParticles, glm::vec3(static_cast<float>(serial)));
            s.scalar.assign(kParticles, static_cast<float>(serial));
            s.fluidCount = serial;
            buffer.publish();
        }
        done.store(true);
    });

    std::uint64_t last = 0, seen = 0, torn = 0, backwards = 0;
    const auto start = std::chrono::steady_clock::now();
    while (last < kFrames && std::chrono::steady_clock::now() - start < std::chrono::seconds(20)) {
        if (!buffer.acquire()) {
            if (done.load() && !buffer.hasFresh()) break;
            continue;
        }
        const sph::Snapshot& s = buffer.front();
        ++seen;
        const float expect = static_cast<float>(s.serial);
        bool whole = s.position.size() == kParticles && s.scalar.size() == kParticles && s.fluidCount == s.serial;
        for (std::size_t i = 0; whole && i < kParticles; ++i)
            whole = s.position[i] == glm::vec3(expect) && s.scalar[i] == expect;
        torn += !whole;
        backwards += s.serial <= last;
        last = s.serial;
    }
    writer.join();
    CHECK(torn == 0);
    CHECK(backwards == 0);
    CHECK(last == kFrames);  // the newest frame always reaches the reader
    CHECK(seen > 1);
    MESSAGE("reader saw " << seen << " of " << kFrames << " frames");
}
