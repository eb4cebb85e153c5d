#include "HeadlessRenderer.h"

namespace sph::render {

HeadlessRenderer::HeadlessRenderer(OffscreenContext& context, std::filesystem::path shaderDir) : context_(context) {
    context_.makeCurrent();
    view_ = std::make_unique<ViewRenderer>(shaderDir);
}

HeadlessRenderer::~HeadlessRenderer() {
    // GL objects are deleted in whichever context is current; make sure it is ours.
    try {
        context_.makeCurrent();
    } catch (...) {
        // A destructor must not throw; the GL objects then go with the context.
    }
    view_.reset();
}

Image HeadlessRenderer::render(const Snapshot& snapshot, const RenderOptions& options, FrameTimings* timings) {
    context_.makeCurrent();
    const PixelRect all{0, 0, context_.width(), context_.height()};
    FrameTimings t;
    view_->draw(snapshot, options, Camera(options.camera), all, all.width, all.height, &t);
    Image image = view_->read(all, false, &t);
    if (timings) *timings = t;
    return image;
}

}  // namespace sph::render
