// sphsim: see README.md. Dispatches to the window, the headless run, the bench or the report.
#include <cstdio>
#include <cstdlib>

#include "HeadlessRun.h"
#include "Options.h"

int main(int argc, char** argv) {
    using namespace sph::app;
    const CommandLine cl = parseCommandLine(argc, argv);
    switch (cl.command) {
    case Command::Exit: return cl.exitCode;
    case Command::Bench: std::fprintf(stderr, "sphsim bench: not built yet\n"); return 2;
    case Command::Report: std::fprintf(stderr, "sphsim report: not built yet\n"); return 2;
    case Command::Run: break;
    }
    const char* display = std::getenv("DISPLAY");
    if (!cl.run.headless && (!display || !*display))
        std::fprintf(stderr, "sphsim: no display found, running headless\n");
    return runHeadless(cl.run);
}
