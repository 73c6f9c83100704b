// OSMesa glue for VTK 9.1 on Debian 12. Linked into each executable that renders headless
// (granbend_enable_osmesa() in render_deps.cmake); must not live in a library, and the
// executable must export its symbols (ENABLE_EXPORTS) so that libGLEW and VTK bind to these.
//
// Debian's VTK uses the system GLEW 2.2, built for GLX: GLEW looks GL functions up through
// glXGetProcAddressARB (glvnd), whose answers (libGLdispatch stubs) do nothing under an OSMesa
// context, and glewInit ends in glxewInit, which fails without a GLX display; VTK accepts only
// GLEW_OK. GLEW's function pointers are process-wide: whichever context called glewInit last
// decides them for every context.
//
// So the lookup answers every core/extension name ("gl...") with OSMesaGetProcAddress, whose
// entry points live in Mesa's shared libglapi and dispatch to whatever Mesa context is current,
// OSMesa or GLX alike (the GLX driver here is Mesa's too, sharing libglapi). GLX names
// ("glX...") go to the real glXGetProcAddressARB. This way GLEW's pointers work for both kinds of
// context, whichever initialised GLEW last (tests/render/test_glx_coexistence.cpp). The direct
// gl* calls behave the same way because libOSMesa comes first among the executable's libraries.
// Consequence: an executable with this glue is Mesa-only (no vendor GLX driver such as NVIDIA's).
//
// glewInit's GLX-only failures count as success while granbend::render works on its OSMesa
// context (it brackets that work with granbend_osmesa_glue_activate). A flag, because
// OSMesaGetCurrentContext() is not NULL while a Mesa GLX context is current either (the two share
// libglapi's "current context").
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
  const char* n = reinterpret_cast<const char*>(name);
  const bool glx_name = n[0] == 'g' && n[1] == 'l' && n[2] == 'X';
  if (!glx_name) return OSMesaGetProcAddress(n);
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
  // glewInit = glewContextInit (the GL part) then glxewInit; these two codes come only from
  // glxewInit, i.e. after the GL part succeeded. The second one is seen when a GLX context was
  // used earlier in the same process.
  const bool glx_only_failure =
      result == GLEW_ERROR_NO_GLX_DISPLAY || result == GLEW_ERROR_GLX_VERSION_11_ONLY;
  if (glx_only_failure && osmesa_current()) return GLEW_OK;
  return result;
}

// LeakSanitizer (sanitize preset): Mesa's OSMesa keeps per-process framebuffer bookkeeping that
// it never frees (a few KB, allocated in OSMesaMakeCurrent), even after OSMesaDestroyContext;
// Mesa's GLX driver leaks a little too (matched only while swrast_dri.so is still mapped at exit:
// see pin_dri_driver() in tests/render/test_glx_coexistence.cpp).
// Only read when the executable is built with -fsanitize=address; unused otherwise.
__attribute__((visibility("default"), used)) const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:swrast_dri.so\nleak:libGLX_mesa.so\n";
}

}  // extern "C"
