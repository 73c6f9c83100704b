// OSMesa glue for VTK 9.1 on Debian 12. Linked into each executable that renders headless
// (granbend_enable_osmesa() in render_deps.cmake); must not live in a library, and the
// executable must export its symbols (ENABLE_EXPORTS) so that libGLEW and VTK bind to these.
//
// Debian's VTK uses the system GLEW 2.2, built for GLX: GLEW looks GL functions up through
// glXGetProcAddressARB (glvnd), whose answers do nothing under an OSMesa context, and glewInit
// ends in glxewInit, which returns GLEW_ERROR_NO_GLX_DISPLAY without an X display; VTK accepts
// only GLEW_OK. So, while granbend::render works on its OSMesa context (it brackets that work
// with granbend_osmesa_glue_activate), the lookup answers with OSMesaGetProcAddress and glewInit's
// GLX-display error counts as success. Otherwise (e.g. VTK's or Qt's GLX context in the GUI) both
// forward to the real functions unchanged.
//
// Why a flag and not OSMesaGetCurrentContext() alone: libOSMesa and Mesa's GLX driver share
// libglapi's "current context", so while a Mesa GLX context is current OSMesaGetCurrentContext()
// is not NULL either, and GLX initialisation would be sent to OSMesa (seen: "GLEW could not be
// initialized: GLX 1.2 and up are not supported", grey frames under Xvfb).
#include <GL/glew.h>  // glewInit, GLEW_OK, GLEW_ERROR_NO_GLX_DISPLAY

#include <dlfcn.h>

// Declared here: <GL/osmesa.h> after <GL/glew.h> does not compile (GLAPI undefined).
extern "C" {
using granbend_osmesa_proc = void (*)();
granbend_osmesa_proc OSMesaGetProcAddress(const char* funcName);
void* OSMesaGetCurrentContext();
}

namespace {

thread_local int active_depth = 0;  // > 0 while granbend::render works on an OSMesa context

using GlxProc = void (*)();
using GlxGetProcAddressFn = GlxProc (*)(const GLubyte*);
using GlewInitFn = GLenum (*)();

bool osmesa_current() { return active_depth > 0 && OSMesaGetCurrentContext() != nullptr; }

template <class Fn>
Fn next_symbol(const char* name) {
  // RTLD_NEXT from the executable: the definition in the shared libraries (libGLX, libGLEW).
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

GlxProc lookup(const GLubyte* name, const char* real_name) {
  if (name == nullptr) return nullptr;
  if (osmesa_current()) return OSMesaGetProcAddress(reinterpret_cast<const char*>(name));
  auto real = next_symbol<GlxGetProcAddressFn>(real_name);
  return real != nullptr ? real(name) : nullptr;
}

}  // namespace

extern "C" {

// Looked up by granbend::render with dlsym(RTLD_DEFAULT, ...); its absence means "no glue".
// on != 0 enters, on == 0 leaves a stretch of work on an OSMesa context (nestable, per thread).
__attribute__((visibility("default"), used)) void granbend_osmesa_glue_activate(int on) {
  active_depth += on != 0 ? 1 : -1;
}

__attribute__((visibility("default"))) GlxProc glXGetProcAddressARB(const GLubyte* name) {
  return lookup(name, "glXGetProcAddressARB");
}

__attribute__((visibility("default"))) GlxProc glXGetProcAddress(const GLubyte* name) {
  return lookup(name, "glXGetProcAddress");
}

__attribute__((visibility("default"))) GLenum GLEWAPIENTRY glewInit() {
  static const auto real = next_symbol<GlewInitFn>("glewInit");
  if (real == nullptr) return GLEW_ERROR_NO_GL_VERSION;
  const GLenum result = real();
  if (result == GLEW_ERROR_NO_GLX_DISPLAY && osmesa_current()) return GLEW_OK;
  return result;
}

// LeakSanitizer (sanitize preset): Mesa's OSMesa keeps per-process framebuffer bookkeeping that
// it never frees (a few KB, allocated in OSMesaMakeCurrent), even after OSMesaDestroyContext.
// Only read when the executable is built with -fsanitize=address; unused otherwise.
__attribute__((visibility("default"), used)) const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\n";
}

}  // extern "C"
