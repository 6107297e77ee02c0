// OpenImageIO adapter: reads the first channel of any image OIIO opens, in the file's own sample
// type, because asking OIIO for float would normalise integer heights (65535 -> 1.0).
#include "terrain/oiio_heightmap.h"

#include <OpenImageIO/imageio.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include <unistd.h>

#include "core/internal.h"

namespace {

// OIIO's messages can span lines; one line reads better inside ours.
std::string one_line(std::string s) {
  for (char &c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? std::string("unknown error") : s;
}

// Maps the file's type to the type we ask OIIO for; false when there is no exact native read.
bool native_type(OIIO::TypeDesc t, terrain_sample_type *out, OIIO::TypeDesc *read_as) {
  using OIIO::TypeDesc;
  switch (t.basetype) {
  case TypeDesc::UINT8: *out = TERRAIN_SAMPLE_U8; *read_as = TypeDesc::UINT8; return true;
  case TypeDesc::INT8: *out = TERRAIN_SAMPLE_I8; *read_as = TypeDesc::INT8; return true;
  case TypeDesc::UINT16: *out = TERRAIN_SAMPLE_U16; *read_as = TypeDesc::UINT16; return true;
  case TypeDesc::INT16: *out = TERRAIN_SAMPLE_I16; *read_as = TypeDesc::INT16; return true;
  case TypeDesc::UINT32: *out = TERRAIN_SAMPLE_U32; *read_as = TypeDesc::UINT32; return true;
  case TypeDesc::INT32: *out = TERRAIN_SAMPLE_I32; *read_as = TypeDesc::INT32; return true;
  case TypeDesc::UINT64: *out = TERRAIN_SAMPLE_U64; *read_as = TypeDesc::UINT64; return true;
  case TypeDesc::INT64: *out = TERRAIN_SAMPLE_I64; *read_as = TypeDesc::INT64; return true;
  // half -> float is exact; float and double are read as they are.
  case TypeDesc::HALF: *out = TERRAIN_SAMPLE_F32; *read_as = TypeDesc::FLOAT; return true;
  case TypeDesc::FLOAT: *out = TERRAIN_SAMPLE_F32; *read_as = TypeDesc::FLOAT; return true;
  case TypeDesc::DOUBLE: *out = TERRAIN_SAMPLE_F64; *read_as = TypeDesc::DOUBLE; return true;
  default: return false;
  }
}

daybake_status read_first_channel(const char *path, long long max_samples, terrain_image *img,
                                  daybake_error *err) {
  // OIIO's "could not open" does not say why; errno does (missing file, permissions). A FIFO or
  // device is refused here rather than waited on.
  int fd = -1;
  long long file_size = 0;
  daybake_status os = db_open_regular(path, 0, 0, &fd, &file_size, err);
  if (os != DAYBAKE_OK) return db_fail_prefix(err, os, "terrain: heightmap: ");
  close(fd);
  if (file_size == 0)
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' is an empty file", path);

  // Keep colour and alpha unassociated: a grey+alpha PNG must not have its heights multiplied
  // by alpha on the way in.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  // Only the reader the extension names: ImageInput::open would go on to try every other reader
  // on a file its own reader refuses, and some of those (ICO, which embeds PNGs) run libpng with
  // its default error handler, which prints to stderr (and were never a heightmap format).
  // (create() given the file's name probes its content with every reader; given the format
  // name, it makes that reader.)
  const char *dot = std::strrchr(path, '.'), *slash = std::strrchr(path, '/');
  std::string ext = dot && (!slash || dot > slash) ? std::string(dot + 1) : std::string();
  for (char &c : ext) c = (char)std::tolower((unsigned char)c);
  if (ext == "ico")
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': ICO files are not read as heightmaps (OpenImageIO "
                   "decodes their PNGs with libpng's printing error handler)", path);
  std::unique_ptr<OIIO::ImageInput> in;
  if (!ext.empty() && ext.find('/') == std::string::npos) in = OIIO::ImageInput::create(ext, false, &config);
  if (!in)
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': no OpenImageIO reader for the extension '%s' %s",
                   path, ext.c_str(), one_line(OIIO::geterror()).c_str());
  OIIO::ImageSpec opened;
  if (!in->open(path, opened, config)) {
    std::string msg = one_line(in->geterror() + " " + OIIO::geterror());
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' is not an image OpenImageIO can read: %s",
                   path, msg.c_str());
  }
  const OIIO::ImageSpec &spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' has no samples (%d x %d, %d channels)",
                   path, spec.width, spec.height, spec.nchannels);
  if (spec.depth > 1 || spec.deep)
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' is a %s image; a flat 2-D image is needed",
                   path, spec.deep ? "deep" : "volume");
  OIIO::TypeDesc file_type = spec.channelformat(0);
  terrain_sample_type type;
  OIIO::TypeDesc read_as;
  if (!native_type(file_type, &type, &read_as))
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' has samples of type %s, which cannot be read as heights",
                   path, file_type.c_str());

  long long limit = max_samples > 0 ? max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  if ((double)spec.width * (double)spec.height > (double)limit)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain: heightmap '%s' declares %d x %d samples, more than the image size limit of %lld "
                   "(raise it with --max-image-samples)", path, spec.width, spec.height, limit);
  // A TIFF's strips or tiles must be able to hold what it declares before its image is allocated
  // (OIIO reads band 1, every band when they are stored apart).
  daybake_status ts = db_tiff_check_file("terrain: heightmap", path, -1, 0, max_samples, err);
  if (ts != DAYBAKE_OK) return ts;
  size_t n = (size_t)spec.width * (size_t)spec.height;
  size_t elem = terrain_sample_size(type);
  if (n > SIZE_MAX / elem)
    return db_fail(err, DAYBAKE_E_NOMEM, "terrain: heightmap '%s' (%d x %d) is too large", path,
                   spec.width, spec.height);
  void *data = db_alloc(n, elem, err);
  if (!data) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "terrain: heightmap '%s': ", path);
  if (!in->read_image(0, 0, 0, 1, read_as, data)) {
    std::string msg = one_line(in->geterror());
    // Some readers also post to the global error; take it, so it is not reported later (or
    // left in a thread's error slot) for an unrelated file.
    std::string global = OIIO::geterror();
    if (msg == "unknown error" && !global.empty()) msg = one_line(global);
    std::free(data);
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: cannot read the samples of heightmap '%s': %s", path,
                   msg.c_str());
  }
  img->width = spec.width;
  img->height = spec.height;
  img->channels = spec.nchannels;
  img->type = type;
  img->data = data;
  std::snprintf(img->format, sizeof img->format, "%s", in->format_name());
  std::snprintf(img->type_name, sizeof img->type_name, "%s", file_type.c_str());
  in->close();
  return DAYBAKE_OK;
}

}  // namespace

extern "C" daybake_status terrain_image_read_first_channel(const char *path, long long max_samples, terrain_image *img,
                                                           daybake_error *err) {
  if (!img) return db_fail(err, DAYBAKE_E_INVALID, "terrain: no image to read '%s' into", path ? path : "(null)");
  std::memset(img, 0, sizeof *img);
  if (!path || !*path) return db_fail(err, DAYBAKE_E_INVALID, "terrain: heightmap path is empty");
  try {
    return read_first_channel(path, max_samples, img, err);
  } catch (const std::bad_alloc &) {
    terrain_image_free(img);
    return db_fail(err, DAYBAKE_E_NOMEM, "terrain: out of memory while reading heightmap '%s'", path);
  } catch (const std::exception &e) {
    terrain_image_free(img);
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: cannot read heightmap '%s': %s", path, e.what());
  } catch (...) {
    terrain_image_free(img);
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: cannot read heightmap '%s': unknown exception", path);
  }
}

extern "C" size_t terrain_sample_size(terrain_sample_type type) {
  switch (type) {
  case TERRAIN_SAMPLE_U8: case TERRAIN_SAMPLE_I8: return 1;
  case TERRAIN_SAMPLE_U16: case TERRAIN_SAMPLE_I16: return 2;
  case TERRAIN_SAMPLE_U32: case TERRAIN_SAMPLE_I32: case TERRAIN_SAMPLE_F32: return 4;
  case TERRAIN_SAMPLE_U64: case TERRAIN_SAMPLE_I64: case TERRAIN_SAMPLE_F64: return 8;
  }
  return 8;
}

extern "C" void terrain_image_free(terrain_image *img) {
  if (!img) return;
  std::free(img->data);
  std::memset(img, 0, sizeof *img);
}
