// The benchmark's water section: each solver's row, and WCSPH's speed against accuracy at two
// speeds of sound.
#include <doctest/doctest.h>

#include <sstream>
#include <string>
#include <vector>

#include "AppTestUtil.h"

using apptest::TempDir;

namespace {

struct WaterRow {
    std::string solver, c0;
    double secondsPerSecond = 0, msPerStep = 0, steps = 0, iterations = 0, meanError = 0, maxError = 0, bytes = 0;
};

std::vector<WaterRow> waterRows(const std::string& out) {
    std::vector<WaterRow> rows;
    std::istringstream in(out.substr(out.find("Water dam break")));
    std::string line;
    std::getline(in, line);  // the title
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
        std::istringstream f(line);
        WaterRow r;
        long particles = 0;
        if (f >> r.solver >> r.c0 >> particles >> r.secondsPerSecond >> r.msPerStep >> r.steps >> r.iterations >>
            r.meanError >> r.maxError >> r.bytes)
            rows.push_back(r);
    }
    return rows;
}

}  // namespace

TEST_CASE("the bench's water section times each solver, and WCSPH at a lower c0 trades accuracy for steps, and --table writes it") {
    TempDir dir("bench");
    apptest::Process p({"bench", "--quick", "--counts", "2000", "--table", (dir / "table.txt").string()}, dir / "out.txt",
                       dir / "err.txt");
    REQUIRE(p.wait(std::chrono::milliseconds(60000)) == 0);
    const std::string out = apptest::readFile(dir / "out.txt");
    // --table writes what the bench prints (docs/bench.txt is made so), and leaves no temporary file.
    CHECK(apptest::readFile(dir / "table.txt") == out);
    CHECK(out.find("Table 1. Minutes per simulated second") != std::string::npos);
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path)) files += e.is_regular_file();
    CHECK(files == 3);  // out.txt, err.txt, table.txt
    REQUIRE(out.find("Water dam break") != std::string::npos);
    const auto rows = waterRows(out);
    REQUIRE(rows.size() == 3);
    CHECK(rows[0].solver == "wcsph");
    CHECK(rows[1].solver == "wcsph");
    CHECK(rows[2].solver == "dfsph");
    CHECK(rows[2].c0 == "-");
    CHECK(std::stod(rows[1].c0) == doctest::Approx(0.4 * std::stod(rows[0].c0)).epsilon(0.01));
    // Density errors grow as (v / c0)^2 and the step as c0 falls.
    CHECK(rows[1].meanError > 4.0 * rows[0].meanError);
    CHECK(rows[1].meanError < 1.0);
    CHECK(rows[1].steps < 0.6 * rows[0].steps);
    CHECK(rows[2].iterations > 1.0);
    CHECK(rows[2].meanError <= 0.05 + 1e-9);  // DFSPH's tolerance
    for (const auto& r : rows) {
        CHECK(r.secondsPerSecond > 0.0);
        CHECK(r.bytes > 100.0);
    }
}
