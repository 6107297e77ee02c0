/* Thin C++17 adapter from include/daybake/color.h to OpenColorIO 2.1: opens configs, builds CPU
 * processors once per bake and applies them to packed float buffers. Every OCIO exception is caught
 * here and turned into a daybake_status whose message names the config file and colour space. */
#include <OpenColorIO/OpenColorIO.h>


#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <mutex>
#include <string>

#include "core/internal.h"
#include "daybake/color.h"

namespace OCIO = OCIO_NAMESPACE;

struct daybake_color_config {
  OCIO::ConstConfigRcPtr config;
  std::string path;
};

struct daybake_color_processor {
  OCIO::ConstCPUProcessorRcPtr cpu;
  bool noop;
};

namespace {

/* Pixels per chunk when a grey buffer is widened to RGB for OCIO: small enough for the stack. */
constexpr size_t kGreyChunk = 1024;

}  // namespace

extern "C" const char *daybake_color_shipped_config(void) {
  /* Looked up once (db_data_path: relative to the installed library or program first). */
  static std::once_flag once;
  static char path[4096];
  std::call_once(once, [] { db_data_path("presets/ocio/config.ocio", path, sizeof path); });
  return path;
}

extern "C" daybake_status daybake_color_config_open(const char *path, daybake_color_config **out,
                                                    daybake_error *err) {
  *out = nullptr;
  const char *env = std::getenv("OCIO");
  std::string chosen, why;
  if (env && *env) {
    chosen = env;
    why = " (from $OCIO)";
  } else if (path && *path) {
    chosen = path;
  } else {
    chosen = daybake_color_shipped_config();
    why = " (shipped config)";
  }
  if (!db_file_readable(chosen.c_str()))
    return db_fail(err, DAYBAKE_E_IO, "OCIO config %s%s: file not found or not readable",
                   chosen.c_str(), why.c_str());
  try {
    auto *cfg = new daybake_color_config;
    try {
      cfg->config = OCIO::Config::CreateFromFile(chosen.c_str());
      cfg->config->validate();
    } catch (...) {
      delete cfg;
      throw;
    }
    cfg->path = chosen;
    *out = cfg;
    return DAYBAKE_OK;
  } catch (const std::bad_alloc &) {
    return db_fail(err, DAYBAKE_E_NOMEM, "OCIO config %s: out of memory", chosen.c_str());
  } catch (const std::exception &e) {
    return db_fail(err, DAYBAKE_E_FORMAT, "OCIO config %s%s: %s", chosen.c_str(), why.c_str(), e.what());
  } catch (...) {
    return db_fail(err, DAYBAKE_E_FORMAT, "OCIO config %s%s: unknown error", chosen.c_str(), why.c_str());
  }
}

extern "C" void daybake_color_config_free(daybake_color_config *cfg) { delete cfg; }

extern "C" const char *daybake_color_config_path(const daybake_color_config *cfg) {
  return cfg ? cfg->path.c_str() : "";
}

extern "C" daybake_status daybake_color_processor_create(const daybake_color_config *cfg,
                                                         const char *src, const char *dst,
                                                         daybake_color_processor **out,
                                                         daybake_error *err) {
  *out = nullptr;
  if (!cfg) return db_fail(err, DAYBAKE_E_INVALID, "colour processor: no OCIO config");
  if (!src || !*src) src = DAYBAKE_CS_LINEAR;
  const char *cpath = cfg->path.c_str();
  if (!dst || !*dst)
    return db_fail(err, DAYBAKE_E_INVALID, "colour processor: empty destination colour space (OCIO config %s)", cpath);
  try {
    const OCIO::ConstConfigRcPtr &c = cfg->config;
    if (!c->getColorSpace(src))
      return db_fail(err, DAYBAKE_E_INVALID, "colour space '%s' is not defined in OCIO config %s", src, cpath);
    OCIO::ConstProcessorRcPtr proc;
    if (c->getColorSpace(dst)) {
      proc = c->getProcessor(src, dst);
    } else {
      /* "DISPLAY/VIEW": split at the first '/'. */
      const char *slash = std::strchr(dst, '/');
      if (!slash)
        return db_fail(err, DAYBAKE_E_INVALID,
                       "colour space '%s' is not defined in OCIO config %s (nor is it a DISPLAY/VIEW pair)",
                       dst, cpath);
      std::string display(dst, (size_t)(slash - dst)), view(slash + 1);
      bool display_found = false;
      for (int i = 0; i < c->getNumDisplays(); i++)
        if (display == c->getDisplay(i)) display_found = true;
      if (!display_found)
        return db_fail(err, DAYBAKE_E_INVALID, "display '%s' (from '%s') is not defined in OCIO config %s",
                       display.c_str(), dst, cpath);
      bool view_found = false;
      for (int i = 0; i < c->getNumViews(display.c_str()); i++)
        if (view == c->getView(display.c_str(), i)) view_found = true;
      if (!view_found)
        return db_fail(err, DAYBAKE_E_INVALID,
                       "view '%s' of display '%s' (from '%s') is not defined in OCIO config %s",
                       view.c_str(), display.c_str(), dst, cpath);
      auto dv = OCIO::DisplayViewTransform::Create();
      dv->setSrc(src);
      dv->setDisplay(display.c_str());
      dv->setView(view.c_str());
      proc = c->getProcessor(dv);
    }
    auto *p = new daybake_color_processor;
    p->cpu = proc->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32, OCIO::OPTIMIZATION_DEFAULT);
    p->noop = p->cpu->isNoOp();
    *out = p;
    return DAYBAKE_OK;
  } catch (const std::bad_alloc &) {
    return db_fail(err, DAYBAKE_E_NOMEM, "colour processor %s -> %s (OCIO config %s): out of memory", src, dst, cpath);
  } catch (const std::exception &e) {
    return db_fail(err, DAYBAKE_E_FORMAT, "colour processor %s -> %s (OCIO config %s): %s", src, dst, cpath, e.what());
  } catch (...) {
    return db_fail(err, DAYBAKE_E_FORMAT, "colour processor %s -> %s (OCIO config %s): unknown error", src, dst, cpath);
  }
}

extern "C" daybake_status daybake_color_processor_apply(const daybake_color_processor *p, float *pixels,
                                                        size_t count, int channels, daybake_error *err) {
  if (!p) return db_fail(err, DAYBAKE_E_INVALID, "colour processor: NULL");
  if (channels != 1 && channels != 3 && channels != 4)
    return db_fail(err, DAYBAKE_E_INVALID, "colour processor: %d channels (1, 3 or 4 expected)", channels);
  if (p->noop || count == 0) return DAYBAKE_OK;
  try {
    /* CPUProcessor::apply is const and thread-safe; each call here uses only its own buffers. */
    if (channels == 1) {
      float rgb[kGreyChunk * 3];
      for (size_t start = 0; start < count; start += kGreyChunk) {
        size_t n = count - start < kGreyChunk ? count - start : kGreyChunk;
        for (size_t i = 0; i < n; i++) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = pixels[start + i];
        OCIO::PackedImageDesc desc(rgb, (long)n, 1, 3);
        p->cpu->apply(desc);
        for (size_t i = 0; i < n; i++) pixels[start + i] = rgb[3 * i + 1];
      }
    } else {
      /* Chunks of at most 65536 pixels keep OCIO's long-typed width well in range. */
      const size_t chunk = (size_t)1 << 16;
      for (size_t start = 0; start < count; start += chunk) {
        size_t n = count - start < chunk ? count - start : chunk;
        OCIO::PackedImageDesc desc(pixels + start * (size_t)channels, (long)n, 1, channels);
        p->cpu->apply(desc);
      }
    }
    return DAYBAKE_OK;
  } catch (const std::exception &e) {
    return db_fail(err, DAYBAKE_E_INTERNAL, "colour processor apply: %s", e.what());
  } catch (...) {
    return db_fail(err, DAYBAKE_E_INTERNAL, "colour processor apply: unknown error");
  }
}

extern "C" int daybake_color_processor_is_noop(const daybake_color_processor *p) {
  return p && p->noop ? 1 : 0;
}

extern "C" void daybake_color_processor_free(daybake_color_processor *p) { delete p; }
