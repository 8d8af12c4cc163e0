#include "shoal/sim/render_gl.h"

#include <GL/osmesa.h>
#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <mutex>
#include <stdexcept>

namespace shoal::sim::gl {
namespace {

// libOSMesa is opened on the first Renderer rather than linked: it brings LLVM and a few dozen
// libraries, a cost every run without rendered cameras (analytic perception, the tools) would
// otherwise pay at start-up.
struct OSMesa {
  decltype(&::OSMesaCreateContextAttribs) create_context_attribs = nullptr;
  decltype(&::OSMesaMakeCurrent) make_current = nullptr;
  decltype(&::OSMesaGetProcAddress) get_proc_address = nullptr;
  decltype(&::OSMesaDestroyContext) destroy_context = nullptr;
};

// `own_namespace`: a copy of the library (and of Mesa and LLVM under it) in a link-map namespace
// of its own, with its own globals; nullopt, with the reason in *why, when that cannot be done.
std::optional<OSMesa> open_osmesa(bool own_namespace, std::string* why = nullptr) {
  void* lib = nullptr;
  std::string tried;
  for (const char* name : {"libOSMesa.so.8", SHOAL_OSMESA_LIBDIR "/libOSMesa.so", "libOSMesa.so"}) {
    lib = own_namespace ? dlmopen(LM_ID_NEWLM, name, RTLD_NOW | RTLD_LOCAL)
                        : dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (lib != nullptr) break;
    const char* err = dlerror();
    tried += std::string("\n  ") + (err ? err : name);
  }
  if (lib == nullptr) {
    if (own_namespace) {
      if (why) *why = tried;
      return std::nullopt;
    }
    throw std::runtime_error(
        "renderer: cannot load Mesa's OSMesa library (Debian package libosmesa6); tried:" + tried);
  }
  OSMesa m;
  m.create_context_attribs = reinterpret_cast<decltype(m.create_context_attribs)>(
      dlsym(lib, "OSMesaCreateContextAttribs"));
  m.make_current = reinterpret_cast<decltype(m.make_current)>(dlsym(lib, "OSMesaMakeCurrent"));
  m.get_proc_address =
      reinterpret_cast<decltype(m.get_proc_address)>(dlsym(lib, "OSMesaGetProcAddress"));
  m.destroy_context =
      reinterpret_cast<decltype(m.destroy_context)>(dlsym(lib, "OSMesaDestroyContext"));
  if (!m.create_context_attribs || !m.make_current || !m.get_proc_address ||
      !m.destroy_context) {
    if (own_namespace) {
      if (why) *why = "\n  the copy lacks OSMesa's entry points";
      dlclose(lib);
      return std::nullopt;
    }
    throw std::runtime_error("renderer: the OSMesa library lacks OSMesaCreateContextAttribs, "
                             "OSMesaMakeCurrent, OSMesaGetProcAddress or OSMesaDestroyContext");
  }
  return m;  // the library stays loaded for the process
}

// One context per thread that renders: an OSMesa context is current on one thread at a time,
// and llvmpipe (LP_NUM_THREADS=0) rasterises on the calling thread. But every context of one
// copy of the library shares its llvmpipe screen, whose rasteriser takes one lock: two threads
// of one copy rasterise in turn (measured: each thread's cube raster 1.6x slower, the pair
// 1.4x faster than one thread, where two processes are 1.9x). So the process's first thread to
// render uses the library as dlopen'ed, and each further thread a copy of its own, loaded with
// dlmopen into a link-map namespace of its own (Mesa and LLVM with it: their globals, the
// screen among them, are then the copy's). A copy serves the one thread that loaded it: handed
// to a second thread after the first had ended, it crashed in LLVM (its thread-local state goes
// with the thread), so RenderFarm keeps its render threads for the process. glibc allows 15
// namespaces besides the base; when no copy can be loaded a thread shares the first (slower,
// the same bytes).
struct Context {
  const OSMesa* osmesa = nullptr;
  OSMesaContext ctx = nullptr;
  unsigned char dummy[4] = {0, 0, 0, 0};  // the default framebuffer; rendering goes to FBOs
  Api api;
  ~Context();
};

std::mutex g_mutex;
const OSMesa* g_osmesa = nullptr;  // the library, opened once for the process
std::string g_renderer;            // GL_RENDERER and GL_VERSION of the first context
pid_t g_main_thread = 0;
int g_contexts = 0;            // threads with a context now
bool g_copies_failed = false;  // dlmopen refused once: share from then on

const OSMesa& library() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_osmesa == nullptr) {
    g_osmesa = new OSMesa(*open_osmesa(/*own_namespace=*/false));  // lives for the process
    g_main_thread = getpid();
  }
  return *g_osmesa;
}

// The library for a new thread's context: the first copy, or (with other threads rendering)
// a copy of its own when one can be had.
const OSMesa& library_for_new_context() {
  const OSMesa& first = library();
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_contexts++ == 0 || g_copies_failed) return first;
  std::string why;
  std::optional<OSMesa> copy = open_osmesa(/*own_namespace=*/true, &why);
  if (!copy) {
    g_copies_failed = true;
    std::fprintf(stderr, "shoal renderer: no separate copy of OSMesa for another render thread; "
                         "the threads share one and rasterise in turn. dlmopen:%s\n",
                 why.c_str());
    return first;
  }
  return *new OSMesa(*copy);  // lives for the process; this thread's alone
}

Context::~Context() {
  // A thread's context goes with the thread. The main thread's lives for the process: at exit
  // Mesa's own teardown may already have run.
  if (osmesa == nullptr || gettid() == g_main_thread) return;
  if (ctx != nullptr) osmesa->destroy_context(ctx);
  std::lock_guard<std::mutex> lock(g_mutex);
  --g_contexts;  // its copy, if it had one, is not used again
}

std::unique_ptr<Context> create() {
  auto c = std::make_unique<Context>();
  const OSMesa& osmesa = library_for_new_context();
  c->osmesa = &osmesa;
  // llvmpipe's worker threads cost more in synchronisation than they gain on images this small
  // (bench/render_bench.cc measures both); an explicit LP_NUM_THREADS in the environment wins.
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  c->ctx = osmesa.create_context_attribs(attribs, nullptr);
  if (c->ctx == nullptr) {
    throw std::runtime_error(
        "renderer: OSMesa could not create an OpenGL 3.3 core context (is Mesa's libOSMesa "
        "with llvmpipe installed?)");
  }
  if (!osmesa.make_current(c->ctx, c->dummy, GL_UNSIGNED_BYTE, 1, 1)) {
    throw std::runtime_error("renderer: OSMesaMakeCurrent failed");
  }
  bool missing = false;
#define SHOAL_GL_LOAD(name)                                                                      \
  c->api.name = reinterpret_cast<decltype(&::name)>(osmesa.get_proc_address(#name));            \
  if (c->api.name == nullptr) {                                                                 \
    std::fprintf(stderr, "shoal renderer: OpenGL entry point %s missing\n", #name);             \
    missing = true;                                                                             \
  }
  SHOAL_GL_FUNCTIONS(SHOAL_GL_LOAD)
#undef SHOAL_GL_LOAD
  if (missing) throw std::runtime_error("renderer: OSMesa lacks OpenGL entry points (see above)");
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_renderer.empty()) {
    const auto* r = reinterpret_cast<const char*>(c->api.glGetString(GL_RENDERER));
    const auto* v = reinterpret_cast<const char*>(c->api.glGetString(GL_VERSION));
    g_renderer = std::string(r ? r : "?") + ", OpenGL " + (v ? v : "?");
    std::fprintf(stderr, "shoal renderer: GL_RENDERER %s\n", g_renderer.c_str());
  }
  return c;
}

thread_local std::unique_ptr<Context> t_context;

}  // namespace

const Api& context() {
  if (t_context == nullptr) t_context = create();
  return t_context->api;
}

const void* current_context_id() { return t_context.get(); }

std::string renderer_string() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_renderer;
}

void check(const Api& g, const char* what) {
  const GLenum e = g.glGetError();
  if (e != GL_NO_ERROR) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "renderer: OpenGL error 0x%04x in %s", e, what);
    throw std::runtime_error(buf);
  }
}

}  // namespace shoal::sim::gl
