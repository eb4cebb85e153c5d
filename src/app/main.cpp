// sphsim: see README.md. Dispatches to the window, the headless run, the bench or the report.
#include <cstdio>
#include <cstdlib>

#include "Bench.h"
#include "HeadlessRun.h"
#include "Options.h"
#include "Report.h"
#include "WindowRun.h"

int main(int argc, char** argv) {
    using namespace sph::app;
    const CommandLine cl = parseCommandLine(argc, argv);
    switch (cl.command) {
    case Command::Exit: return cl.exitCode;
    case Command::Bench: return runBench(cl.bench);
    case Command::Report: return runReport(cl.report);
    case Command::Run: break;
    }
    const char* display = std::getenv("DISPLAY");
    if (!cl.run.headless && display && *display) {
        const int code = runWindow(cl.run);
        if (code != kExitNoWindow) return code;
        std::fprintf(stderr, "sphsim: no window could be opened, running headless\n");
    } else if (!cl.run.headless) {
        std::fprintf(stderr, "sphsim: no display found, running headless\n");
    }
    return runHeadless(cl.run);
}
