// Offscreen render targets for multi-pass rendering: a 2D texture of one format and a
// framebuffer object that draws into one colour texture and, optionally, a shared depth texture.
// The GL context must be current for every call, including the destructors.
#pragma once

namespace sph::render {

// A 2D texture with nearest or linear filtering, clamped at the edges. Storage is (re)allocated
// by resize(); its contents are undefined until drawn into.
class Texture2D {
public:
    // internalFormat e.g. GL_R32F, GL_RGBA8, GL_DEPTH_COMPONENT24; format/type describe the
    // (unused) upload, as glTexImage2D needs them to be compatible.
    Texture2D(unsigned int internalFormat, unsigned int format, unsigned int type, bool linear);
    ~Texture2D();
    Texture2D(const Texture2D&) = delete;
    Texture2D& operator=(const Texture2D&) = delete;

    void resize(int width, int height);  // no-op when the size is unchanged
    unsigned int id() const { return texture_; }
    int width() const { return width_; }
    int height() const { return height_; }
    void bind(int unit) const;  // to GL_TEXTURE0 + unit

private:
    unsigned int texture_ = 0;
    unsigned int internalFormat_, format_, type_;
    int width_ = 0, height_ = 0;
};

// A framebuffer object with one colour attachment and an optional depth attachment. Call
// attach() after the textures were resized (re-attaching is cheap).
class Framebuffer {
public:
    Framebuffer();
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    // Attaches color (and depth, when not null) and checks completeness; throws
    // std::runtime_error naming the status when the driver rejects the combination.
    void attach(const Texture2D& color, const Texture2D* depth);
    // Binds for drawing and sets the viewport to the colour texture's size.
    void bind() const;
    unsigned int id() const { return fbo_; }

private:
    unsigned int fbo_ = 0;
    int width_ = 0, height_ = 0;
};

}  // namespace sph::render
