#include "render/offscreen_frame.hpp"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cstring>

namespace granbend::render {

namespace {

using GlGetStringFn = const GLubyte* (*)(GLenum);
using GlGetIntegervFn = void (*)(GLenum, GLint*);

std::string gl_string(GlGetStringFn get, GLenum name) {
  const GLubyte* s = get != nullptr ? get(name) : nullptr;
  return s != nullptr ? std::string(reinterpret_cast<const char*>(s)) : std::string();
}

// The shared object that defines `symbol` in the process's global lookup scope ("" if none).
std::string defining_object(const char* symbol) {
  void* address = dlsym(RTLD_DEFAULT, symbol);
  Dl_info info{};
  if (address == nullptr || dladdr(address, &info) == 0 || info.dli_fname == nullptr) return {};
  return info.dli_fname;
}

using GlueActivateFn = void (*)(int);

// The two process-wide conditions without which VTK renders nothing (black frames, or "GLEW could
// not be initialized"); both are set up by granbend_enable_osmesa() in CMake. Returns the glue's
// switch (render/osmesa_glue.cpp).
GlueActivateFn check_process_setup() {
  auto activate = reinterpret_cast<GlueActivateFn>(dlsym(RTLD_DEFAULT, "granbend_osmesa_glue_activate"));
  if (activate == nullptr) {
    throw HeadlessContextError(
        "headless rendering: this executable lacks the OSMesa glue (glXGetProcAddressARB/glewInit "
        "overrides); build it with granbend_enable_osmesa(<target>) in CMake (ENABLE_EXPORTS)");
  }
  const std::string gl_owner = defining_object("glGetString");
  if (gl_owner.find("OSMesa") == std::string::npos) {
    throw HeadlessContextError(
        "headless rendering: glGetString resolves to '" + gl_owner +
        "' instead of libOSMesa, so VTK's direct GL calls would miss the OSMesa context; "
        "libOSMesa must come before libOpenGL/libGL among the executable's libraries "
        "(call granbend_enable_osmesa(<target>) before target_link_libraries)");
  }
  return activate;
}

// GLX, looked up at run time (libGLX is loaded with VTK's OpenGL module); no X headers here.
struct GlxApi {
  using GetContextFn = void* (*)();
  using GetDisplayFn = void* (*)();
  using GetDrawableFn = unsigned long (*)();
  using MakeContextCurrentFn = int (*)(void*, unsigned long, unsigned long, void*);
  GetContextFn get_context = nullptr;
  GetDisplayFn get_display = nullptr;
  GetDrawableFn get_draw = nullptr;
  GetDrawableFn get_read = nullptr;
  MakeContextCurrentFn make_current = nullptr;

  static const GlxApi& get() {
    static const GlxApi api = [] {
      GlxApi a;
      a.get_context = reinterpret_cast<GetContextFn>(dlsym(RTLD_DEFAULT, "glXGetCurrentContext"));
      a.get_display = reinterpret_cast<GetDisplayFn>(dlsym(RTLD_DEFAULT, "glXGetCurrentDisplay"));
      a.get_draw = reinterpret_cast<GetDrawableFn>(dlsym(RTLD_DEFAULT, "glXGetCurrentDrawable"));
      a.get_read = reinterpret_cast<GetDrawableFn>(dlsym(RTLD_DEFAULT, "glXGetCurrentReadDrawable"));
      a.make_current =
          reinterpret_cast<MakeContextCurrentFn>(dlsym(RTLD_DEFAULT, "glXMakeContextCurrent"));
      if (!a.get_context || !a.get_display || !a.get_draw || !a.get_read || !a.make_current) a = GlxApi{};
      return a;
    }();
    return api;
  }
};

// A stretch of work on an OSMesa context, on this thread:
//  - the glue answers GLEW's lookups for OSMesa (granbend_osmesa_glue_activate),
//  - a GLX context that was current (VTK's X window, Qt's widget in the GUI) is released first
//    and made current again afterwards. Mesa's GLX and OSMesa share libglapi's notion of the
//    current context while GLX (glvnd) keeps its own: without this, after a frame here GLX
//    would still report its context current, VTK's X window would skip glXMakeCurrent and draw
//    into the OSMesa context (seen: a crash in glXSwapBuffers).
class OsmesaScope {
 public:
  explicit OsmesaScope(GlueActivateFn activate) : activate_(activate) {
    const GlxApi& glx = GlxApi::get();
    if (glx.get_context != nullptr && (glx_context_ = glx.get_context()) != nullptr) {
      glx_display_ = glx.get_display();
      glx_draw_ = glx.get_draw();
      glx_read_ = glx.get_read();
      glx.make_current(glx_display_, 0, 0, nullptr);
    }
    if (activate_ != nullptr) activate_(1);
  }
  ~OsmesaScope() {
    if (activate_ != nullptr) activate_(0);
    if (glx_context_ != nullptr) {
      OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
      GlxApi::get().make_current(glx_display_, glx_draw_, glx_read_, glx_context_);
    }
  }
  OsmesaScope(const OsmesaScope&) = delete;
  OsmesaScope& operator=(const OsmesaScope&) = delete;

 private:
  GlueActivateFn activate_;
  void* glx_context_ = nullptr;
  void* glx_display_ = nullptr;
  unsigned long glx_draw_ = 0;
  unsigned long glx_read_ = 0;
};

}  // namespace

RgbaImage::Pixel RgbaImage::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width || y >= height) {
    throw std::out_of_range("RgbaImage::at(" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside " + std::to_string(width) + "x" + std::to_string(height));
  }
  const auto i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                  static_cast<std::size_t>(x)) * 4;
  return {pixels[i], pixels[i + 1], pixels[i + 2], pixels[i + 3]};
}

struct OffscreenFrame::Impl {
  int width;
  int height;
  GlProfile profile;

  OSMesaContext context = nullptr;
  // The context's default framebuffer (RGBA8, the frame's size). VTK draws into its own
  // framebuffer objects and the frame is read from those, so this stays blank with NoBlit.
  std::vector<std::uint8_t> buffer;
  int buffer_width = 0;
  int buffer_height = 0;
  GlueActivateFn glue = nullptr;
  int max_size = 0;  // largest width or height the context can render (VTK's framebuffers)
  std::string version;
  std::string renderer_name;

  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkUnsignedCharArray> readback;  // reused between frames
  vtkSmartPointer<vtkCallbackCommand> make_current_cb;
  vtkSmartPointer<vtkCallbackCommand> is_current_cb;

  Impl(int w, int h, GlProfile p) : width(w), height(h), profile(p) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  ~Impl() {
    if (context == nullptr) return;
    const OsmesaScope scope(glue);
    if (window != nullptr) {
      // VTK frees its GL objects (shaders, buffers, textures) with the context current: bind it
      // to the buffer it has (the size may have been changed to an impossible one since).
      std::uint32_t pixel = 0;
      if (buffer_width > 0) {
        OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, buffer_width, buffer_height);
      } else {
        OSMesaMakeCurrent(context, &pixel, GL_UNSIGNED_BYTE, 1, 1);
      }
      window->RemoveAllObservers();
      window->Finalize();
      if (vtkRendererCollection* renderers = window->GetRenderers()) {
        renderers->InitTraversal();
        while (vtkRenderer* r = renderers->GetNextItem()) r->SetRenderWindow(nullptr);
        renderers->RemoveAllItems();
      }
      window = nullptr;
    }
    if (OSMesaGetCurrentContext() == context) OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(context);
  }

  // Binds the context to a buffer of the current size (reallocated after a resize).
  void make_current() {
    if (max_size > 0 && (width > max_size || height > max_size)) {
      throw HeadlessContextError("headless rendering: a " + std::to_string(width) + "x" +
                                 std::to_string(height) + " frame exceeds this context's limit of " +
                                 std::to_string(max_size) + " pixels a side");
    }
    if (buffer_width != width || buffer_height != height) {
      buffer.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
      buffer_width = width;
      buffer_height = height;
    }
    if (OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height) == GL_FALSE) {
      throw HeadlessContextError("headless rendering: OSMesaMakeCurrent failed for a " +
                                 std::to_string(width) + "x" + std::to_string(height) + " buffer");
    }
  }

  // Runs inside an OsmesaScope (ensure_context).
  void create_context() {
    const bool core = profile == GlProfile::Core32;
    const int attributes[] = {
        OSMESA_FORMAT, OSMESA_RGBA,
        OSMESA_DEPTH_BITS, 24,
        OSMESA_STENCIL_BITS, 8,
        OSMESA_ACCUM_BITS, 0,
        OSMESA_PROFILE, core ? OSMESA_CORE_PROFILE : OSMESA_COMPAT_PROFILE,
        OSMESA_CONTEXT_MAJOR_VERSION, core ? 3 : 2,
        OSMESA_CONTEXT_MINOR_VERSION, core ? 2 : 1,
        0};
    context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context == nullptr) {
      throw HeadlessContextError(std::string("headless rendering: OSMesaCreateContextAttribs failed (") +
                                 (core ? "core profile 3.2" : "compatibility profile") +
                                 ", RGBA, depth 24, stencil 8)");
    }
    // First bound to a 1x1 buffer, to learn the size limits before allocating the frame's buffer.
    std::uint32_t probe_pixel = 0;
    if (OSMesaMakeCurrent(context, &probe_pixel, GL_UNSIGNED_BYTE, 1, 1) == GL_FALSE) {
      throw HeadlessContextError("headless rendering: OSMesaMakeCurrent failed on a new context");
    }
    auto get_string = reinterpret_cast<GlGetStringFn>(OSMesaGetProcAddress("glGetString"));
    version = gl_string(get_string, GL_VERSION);
    renderer_name = gl_string(get_string, GL_RENDERER);
    if (version.empty()) {
      throw HeadlessContextError("headless rendering: the OSMesa context answers no GL_VERSION");
    }
    // VTK's framebuffer objects and the OSMesa buffer both limit the frame size.
    auto get_integers = reinterpret_cast<GlGetIntegervFn>(OSMesaGetProcAddress("glGetIntegerv"));
    GLint renderbuffer = 0, viewport[2] = {0, 0}, osmesa_w = 0, osmesa_h = 0;
    if (get_integers != nullptr) {
      get_integers(GL_MAX_RENDERBUFFER_SIZE, &renderbuffer);
      get_integers(GL_MAX_VIEWPORT_DIMS, viewport);
    }
    OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &osmesa_w);
    OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &osmesa_h);
    max_size = std::min({renderbuffer, viewport[0], viewport[1], osmesa_w, osmesa_h});
    make_current();  // the frame's own buffer; throws if the size is over the limit

    window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    window->SetSize(width, height);
    window->SetMultiSamples(0);
    // VTK renders into its own framebuffer objects; the frame is read back from its display
    // framebuffer (glReadPixels). Blitting it into the OSMesa buffer as well (BlitToHardware +
    // glFinish) gives the same pixels but costs about 9 ms more per 1024x1024 frame on llvmpipe.
    window->SetFrameBlitModeToNoBlit();
    window->SetIsCurrent(true);
    window->SetReadyForRendering(true);
    window->SetMapped(1);

    // VTK asks the generic window to make its context current and whether it is; answer with ours.
    make_current_cb = vtkSmartPointer<vtkCallbackCommand>::New();
    make_current_cb->SetClientData(this);
    make_current_cb->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
      try {  // no exception through VTK; if this fails, IsCurrent() says so and VTK skips the frame
        static_cast<Impl*>(self)->make_current();
      } catch (...) {
      }
    });
    is_current_cb = vtkSmartPointer<vtkCallbackCommand>::New();
    is_current_cb->SetClientData(this);
    is_current_cb->SetCallback([](vtkObject*, unsigned long, void* self, void* call_data) {
      *static_cast<bool*>(call_data) = OSMesaGetCurrentContext() == static_cast<Impl*>(self)->context;
    });
    window->AddObserver(vtkCommand::WindowMakeCurrentEvent, make_current_cb);
    window->AddObserver(vtkCommand::WindowIsCurrentEvent, is_current_cb);

    if (!window->InitializeFromCurrentContext()) {
      std::string message = "headless rendering: VTK could not initialise on the OSMesa context (" +
                            version + ")";
      const std::string support = window->GetOpenGLSupportMessage();
      if (!support.empty()) message += ": " + support;
      window = nullptr;
      throw HeadlessContextError(message);
    }
  }

  void ensure_context() {
    if (context != nullptr) return;
    glue = check_process_setup();
    const OsmesaScope scope(glue);  // also around the clean-up: it must not unbind a GLX context
    try {
      create_context();
    } catch (...) {
      window = nullptr;
      if (context != nullptr) {
        OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
        OSMesaDestroyContext(context);
        context = nullptr;
      }
      buffer_width = buffer_height = 0;
      throw;
    }
  }

  void render(vtkRenderer& renderer, RgbaImage& out) {
    ensure_context();
    const OsmesaScope scope(glue);
    make_current();
    if (window->GetSize()[0] != width || window->GetSize()[1] != height) window->SetSize(width, height);

    vtkRendererCollection* renderers = window->GetRenderers();
    if (renderers->GetNumberOfItems() != 1 || !renderers->IsItemPresent(&renderer)) {
      std::vector<vtkRenderer*> old;
      renderers->InitTraversal();
      while (vtkRenderer* r = renderers->GetNextItem()) old.push_back(r);
      for (vtkRenderer* r : old) window->RemoveRenderer(r);
      window->AddRenderer(&renderer);
    }

    window->Render();
    const int read = window->GetRGBACharPixelData(0, 0, width - 1, height - 1, /*front=*/1, readback, 0);
    if (read != 1 || readback->GetNumberOfValues() != static_cast<vtkIdType>(buffer.size())) {
      throw HeadlessContextError("headless rendering: reading the " + std::to_string(width) + "x" +
                                 std::to_string(height) + " frame back failed (status " +
                                 std::to_string(read) + ", " +
                                 std::to_string(readback->GetNumberOfValues()) + " bytes)");
    }

    out.width = width;
    out.height = height;
    out.pixels.resize(buffer.size());
    const std::uint8_t* in = readback->GetPointer(0);
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height; ++y) {  // GL's rows are bottom first
      std::memcpy(out.pixels.data() + static_cast<std::size_t>(y) * row,
                  in + static_cast<std::size_t>(height - 1 - y) * row, row);
    }
    // An opaque frame whatever the renderer's background alpha (VTK's default is 0).
    for (std::size_t i = 3; i < out.pixels.size(); i += 4) out.pixels[i] = 255;
  }
};

namespace {
void check_size(int width, int height) {
  if (width < 1 || height < 1) {
    throw std::invalid_argument("OffscreenFrame: size must be at least 1x1, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
}
}  // namespace

OffscreenFrame::OffscreenFrame(int width, int height, GlProfile profile) {
  check_size(width, height);
  impl_ = std::make_unique<Impl>(width, height, profile);
}

OffscreenFrame::~OffscreenFrame() = default;
OffscreenFrame::OffscreenFrame(OffscreenFrame&&) noexcept = default;
OffscreenFrame& OffscreenFrame::operator=(OffscreenFrame&&) noexcept = default;

void OffscreenFrame::resize(int width, int height) {
  check_size(width, height);
  impl_->width = width;
  impl_->height = height;
}

int OffscreenFrame::width() const noexcept { return impl_->width; }
int OffscreenFrame::height() const noexcept { return impl_->height; }
bool OffscreenFrame::has_context() const noexcept { return impl_->context != nullptr; }
RgbaImage OffscreenFrame::render(vtkRenderer& renderer) {
  RgbaImage image;
  impl_->render(renderer, image);
  return image;
}
void OffscreenFrame::render(vtkRenderer& renderer, RgbaImage& out) { impl_->render(renderer, out); }
const std::string& OffscreenFrame::gl_version() const noexcept { return impl_->version; }
const std::string& OffscreenFrame::gl_renderer() const noexcept { return impl_->renderer_name; }

void write_png(const RgbaImage& image, const std::filesystem::path& path) {
  if (image.empty() || image.pixels.size() != static_cast<std::size_t>(image.width) *
                                                  static_cast<std::size_t>(image.height) * 4) {
    throw std::invalid_argument("write_png: empty or inconsistent image");
  }
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 4);
  auto* out = static_cast<std::uint8_t*>(data->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(image.width) * 4;
  for (int y = 0; y < image.height; ++y) {  // vtkImageData rows are bottom first
    std::memcpy(out + static_cast<std::size_t>(image.height - 1 - y) * row,
                image.pixels.data() + static_cast<std::size_t>(y) * row, row);
  }
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(data);
  const std::string name = path.string();
  writer->SetFileName(name.c_str());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(path)) {
    throw std::runtime_error("write_png: could not write " + name);
  }
}

RgbaImage read_png(const std::filesystem::path& path) {
  const std::string name = path.string();
  vtkNew<vtkPNGReader> reader;
  if (!std::filesystem::exists(path) || reader->CanReadFile(name.c_str()) == 0) {
    throw std::runtime_error("read_png: not a readable PNG: " + name);
  }
  reader->SetFileName(name.c_str());
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  const int* dims = data->GetDimensions();
  vtkDataArray* scalars = data->GetPointData()->GetScalars();
  auto* chars = vtkUnsignedCharArray::SafeDownCast(scalars);
  if (reader->GetErrorCode() != 0 || chars == nullptr || dims[0] < 1 || dims[1] < 1) {
    throw std::runtime_error("read_png: could not read 8-bit PNG " + name);
  }
  const int components = chars->GetNumberOfComponents();
  RgbaImage image;
  image.width = dims[0];
  image.height = dims[1];
  image.pixels.resize(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 4);
  const std::uint8_t* in = chars->GetPointer(0);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* src_row =
        in + static_cast<std::size_t>(image.height - 1 - y) * static_cast<std::size_t>(image.width) *
                 static_cast<std::size_t>(components);
    std::uint8_t* dst_row = image.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) * 4;
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* s = src_row + static_cast<std::size_t>(x) * static_cast<std::size_t>(components);
      std::uint8_t* d = dst_row + static_cast<std::size_t>(x) * 4;
      switch (components) {
        case 1: d[0] = d[1] = d[2] = s[0]; d[3] = 255; break;
        case 2: d[0] = d[1] = d[2] = s[0]; d[3] = s[1]; break;
        case 3: d[0] = s[0]; d[1] = s[1]; d[2] = s[2]; d[3] = 255; break;
        default: d[0] = s[0]; d[1] = s[1]; d[2] = s[2]; d[3] = s[3]; break;
      }
    }
  }
  return image;
}

}  // namespace granbend::render
