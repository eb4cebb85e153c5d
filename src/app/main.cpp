// sphsim: see README.md. Dispatches to the window, the headless run, the bench or the report.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "Bench.h"
#include "HeadlessRun.h"
#include "Options.h"
#include "OutputPaths.h"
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
        // The window's outputs are checked before it opens (the headless run checks all its
        // outputs itself, once the scene has loaded).
        if (!cl.run.screenshot.empty() || !cl.run.statsFile.empty() || !cl.run.probesFile.empty()) {
            std::vector<std::string> files{cl.run.scene};
            try {
                files = sph::script::loadScene(cl.run.scene, cl.run.sets).files;
            } catch (const std::exception&) {
                // the run reports a bad scene
            }
            RunOptions windowOutputs = cl.run;  // the window writes only these
            windowOutputs.pngEvery = windowOutputs.exportEvery = 0;
            windowOutputs.video.clear();
            sph::OutputSet outputs;
            if (auto why = claimRunOutputs(windowOutputs, files, true, outputs)) {
                std::fprintf(stderr, "sphsim: %s\n", why->c_str());
                return kExitBadInput;
            }
        }
        const int code = runWindow(cl.run);
        if (code != kExitNoWindow) return code;
        std::fprintf(stderr, "sphsim: no window could be opened, running headless\n");
    } else if (!cl.run.headless) {
        std::fprintf(stderr, "sphsim: no display found, running headless\n");
    }
    return runHeadless(cl.run);
}
