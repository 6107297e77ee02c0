// OpenImageIO adapter behind oiio_image.h: the only C++ in the encode stage. Exceptions never
// cross into C: every entry point catches them and reports a message naming the file.
#include "encode/oiio_image.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <strings.h>
#include <exception>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include "core/internal.h"

namespace {

daybake_status fail(daybake_error *err, daybake_status status, const std::string &msg) {
  if (err) {
    std::snprintf(err->message, sizeof err->message, "%s", msg.c_str());
    err->status = status;
  }
  return status;
}

OIIO::TypeDesc to_typedesc(db_pixel_type t) {
  switch (t) {
  case DB_PIXEL_U8: return OIIO::TypeDesc::UINT8;
  case DB_PIXEL_U16: return OIIO::TypeDesc::UINT16;
  case DB_PIXEL_HALF: return OIIO::TypeDesc::HALF;
  case DB_PIXEL_FLOAT: return OIIO::TypeDesc::FLOAT;
  }
  return OIIO::TypeDesc::UNKNOWN;
}

bool from_typedesc(OIIO::TypeDesc t, db_pixel_type *out) {
  if (t == OIIO::TypeDesc::UINT8) *out = DB_PIXEL_U8;
  else if (t == OIIO::TypeDesc::UINT16) *out = DB_PIXEL_U16;
  else if (t == OIIO::TypeDesc::HALF) *out = DB_PIXEL_HALF;
  else if (t == OIIO::TypeDesc::FLOAT) *out = DB_PIXEL_FLOAT;
  else return false;
  return true;
}

// PNG keeps only text chunks, so numbers are written as text there to survive.
OIIO::ImageSpec make_spec(const db_image &im, const char *compression, bool numbers_as_text) {
  OIIO::ImageSpec spec(im.width, im.height, im.channels, to_typedesc(im.type));
  spec.channelnames.clear();
  if (im.channels == 1) spec.channelnames = {"Y"};
  else if (im.channels == 3) spec.channelnames = {"R", "G", "B"};
  else if (im.channels == 4) { spec.channelnames = {"R", "G", "B", "A"}; spec.alpha_channel = 3; }
  if (compression && *compression) spec.attribute("compression", compression);
  if (im.name && *im.name) spec.attribute("oiio:subimagename", im.name);
  for (int a = 0; a < im.nattrs; a++) {
    const db_image_attr &at = im.attrs[a];
    switch (at.kind) {
    case DB_ATTR_TEXT: spec.attribute(at.name, at.text ? at.text : ""); break;
    case DB_ATTR_INT:
      if (numbers_as_text) spec.attribute(at.name, std::to_string(at.ivalue));
      else spec.attribute(at.name, at.ivalue);
      break;
    case DB_ATTR_FLOAT:
      if (numbers_as_text) {
        char text[64];
        std::snprintf(text, sizeof text, "%.6f", at.fvalue);
        spec.attribute(at.name, text);
      } else {
        spec.attribute(at.name, (float)at.fvalue);
      }
      break;
    }
  }
  // OpenEXR output stamps the wall-clock time as DateTime when none is given, which would make
  // two bakes of the same scene differ in bytes. The frame's own instant (EXIF form) is stable
  // and says what the image shows.
  std::string utc = spec.get_string_attribute("daybake:utc");
  if (utc.size() >= 19 && utc[4] == '-' && utc[10] == 'T') {
    std::string exif = utc.substr(0, 19);
    exif[4] = exif[7] = ':';
    exif[10] = ' ';
    spec.attribute("DateTime", exif);
  } else if (!spec.find_attribute("DateTime")) {
    spec.attribute("DateTime", "1970:01:01 00:00:00");
  }
  return spec;
}

// Writes through `proxy` (the temp file db_temp_open created) so that OIIO never opens a path of
// its own: a name in the output folder could be swapped for a symlink between create and open.
daybake_status write_images(const char *format_path, const char *write_path, OIIO::Filesystem::IOProxy *proxy,
                            const db_image *images, int count, const char *compression, db_image_loader loader,
                            void *ctx, daybake_error *err) {
  auto out = OIIO::ImageOutput::create(format_path);
  if (!out) {
    return fail(err, DAYBAKE_E_UNSUPPORTED,
                std::string(format_path) + ": no OpenImageIO writer for this extension: " + OIIO::geterror());
  }
  if (count > 1 && !out->supports("multiimage")) {
    return fail(err, DAYBAKE_E_UNSUPPORTED,
                std::string(format_path) + ": this format cannot hold several subimages");
  }
  if (!out->supports("ioproxy") || !out->set_ioproxy(proxy)) {
    return fail(err, DAYBAKE_E_UNSUPPORTED,
                std::string(format_path) + ": this OpenImageIO cannot write the format to an open file");
  }
  bool numbers_as_text = std::strcmp(out->format_name(), "png") == 0;
  std::vector<OIIO::ImageSpec> specs;
  specs.reserve(count);
  for (int i = 0; i < count; i++) specs.push_back(make_spec(images[i], compression, numbers_as_text));
  bool ok = count > 1 ? out->open(write_path, count, specs.data()) : out->open(write_path, specs[0]);
  if (!ok) {
    return fail(err, DAYBAKE_E_IO, std::string(write_path) + ": cannot open for writing: " + out->geterror());
  }
  for (int i = 0; i < count; i++) {
    if (i > 0 && !out->open(write_path, specs[i], OIIO::ImageOutput::AppendSubimage)) {
      std::string msg = std::string(write_path) + ": cannot append subimage " + std::to_string(i) + ": " +
                        out->geterror();
      out->close();
      return fail(err, DAYBAKE_E_IO, msg);
    }
    const void *px = images[i].pixels;
    if (!px) {
      if (!loader) {
        out->close();
        return fail(err, DAYBAKE_E_INTERNAL, std::string(write_path) + ": no pixels for subimage");
      }
      daybake_status ls = loader(ctx, i, &px, err);
      if (ls != DAYBAKE_OK) {
        out->close();
        return ls;
      }
    }
    if (!out->write_image(to_typedesc(images[i].type), px)) {
      std::string msg = std::string(write_path) + ": write failed: " + out->geterror();
      out->close();
      return fail(err, DAYBAKE_E_IO, msg);
    }
  }
  if (!out->close()) {
    return fail(err, DAYBAKE_E_IO, std::string(write_path) + ": close failed: " + out->geterror());
  }
  return DAYBAKE_OK;
}

// Errors a reader posts stay in its own error slot (in->geterror) or OIIO's per-thread one, which
// is drained into our message: nothing is printed, no process-wide handler is installed.
daybake_status read_images(const char *path, int fd, long long max_samples, db_image_visitor visit,
                           db_image_rows_visitor rows_visit, void *ctx, daybake_error *err) {
  // A TIFF's strips or tiles must be able to hold what they declare before OIIO allocates and
  // decodes them (src/core/tiff_check.c): subimage 0 before the file is opened, each later one
  // before it is read.
  daybake_status ts = db_tiff_check_file("image", path, fd, 0, max_samples, err);
  if (ts != DAYBAKE_OK) return ts;
  std::unique_ptr<OIIO::ImageInput> in;
  if (fd >= 0) {
    in = OIIO::ImageInput::create(path);
    std::string via = "/proc/self/fd/" + std::to_string(fd);
    OIIO::ImageSpec spec;
    if (in && !in->open(via, spec)) {
      std::string msg = in->geterror();
      return fail(err, DAYBAKE_E_IO, std::string(path) + ": cannot read image: " + msg + OIIO::geterror());
    }
  } else {
    in = OIIO::ImageInput::open(path);
  }
  if (!in) return fail(err, DAYBAKE_E_IO, std::string(path) + ": cannot read image: " + OIIO::geterror());
  long long limit = max_samples > 0 ? max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  std::vector<unsigned char> buf;
  for (int sub = 0; in->seek_subimage(sub, 0); sub++) {
    const bool tiff = !std::strcmp(in->format_name(), "tiff");
    // Each TIFF subimage is found by walking the directory chain from the start (libtiff, under
    // both OIIO and the block check), so N pages cost N^2 directory reads: a 400 KB file of 4000
    // one-sample pages took 94 s to checksum. daybake writes one page per TIFF frame.
    if (tiff && sub >= DB_IMAGE_MAX_TIFF_SUBIMAGES)
      return fail(err, DAYBAKE_E_FORMAT, std::string(path) + ": a TIFF of more than " +
                                             std::to_string(DB_IMAGE_MAX_TIFF_SUBIMAGES) +
                                             " subimages (pages); at most that many are read");
    if (sub > 0 && tiff && (ts = db_tiff_check_file("image", path, fd, sub, max_samples, err)) != DAYBAKE_OK)
      return ts;
    const OIIO::ImageSpec &spec = in->spec();
    db_image im{};
    if (!from_typedesc(spec.format, &im.type)) {
      return fail(err, DAYBAKE_E_FORMAT, std::string(path) + ": unsupported pixel type " + spec.format.c_str());
    }
    if (spec.depth > 1 || spec.deep) return fail(err, DAYBAKE_E_FORMAT, std::string(path) + ": volume or deep image");
    if ((double)spec.width * (double)spec.height > (double)limit || spec.width < 0 || spec.height < 0) {
      return fail(err, DAYBAKE_E_INVALID, std::string(path) + ": subimage " + std::to_string(sub) + " declares " +
                                              std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                                              " samples, more than the image size limit of " + std::to_string(limit) +
                                              " (--max-image-samples)");
    }
    im.width = spec.width;
    im.height = spec.height;
    im.channels = spec.nchannels;
    std::string name = spec.get_string_attribute("oiio:subimagename");
    im.name = name.c_str();
    size_t row_bytes = (size_t)spec.width * (size_t)spec.nchannels * db_pixel_type_size(im.type);
    if (rows_visit) { /* a band of rows at a time: the memory of a band, not of the image */
      long long band = row_bytes ? (long long)(DB_IMAGE_READ_BAND_BYTES / row_bytes) : 1;
      if (band < 1) band = 1;
      if (band > spec.height) band = spec.height > 0 ? spec.height : 1;
      buf.resize(row_bytes > 0 ? row_bytes * (size_t)band : 1);
      int stop = 0;
      for (int y = 0; y < spec.height && !stop; y += (int)band) {
        int rows = y + band <= spec.height ? (int)band : spec.height - y;
        if (!in->read_scanlines(sub, 0, spec.y + y, spec.y + y + rows, 0, 0, spec.nchannels, spec.format, buf.data())) {
          return fail(err, DAYBAKE_E_FORMAT, std::string(path) + ": cannot decode subimage " + std::to_string(sub) +
                                                 ": " + in->geterror());
        }
        im.pixels = buf.data();
        stop = rows_visit(ctx, sub, &im, y, rows);
      }
      if (stop) break;
      continue;
    }
    size_t bytes = row_bytes * (size_t)spec.height;
    buf.resize(bytes ? bytes : 1);
    if (!in->read_image(sub, 0, 0, spec.nchannels, spec.format, buf.data())) {
      return fail(err, DAYBAKE_E_FORMAT, std::string(path) + ": cannot decode subimage " + std::to_string(sub) +
                                             ": " + in->geterror());
    }
    im.pixels = buf.data();
    if (visit(ctx, sub, &im)) break;
  }
  in->close();
  return DAYBAKE_OK;
}

}  // namespace

extern "C" {

size_t db_pixel_type_size(db_pixel_type t) {
  switch (t) {
  case DB_PIXEL_U8: return 1;
  case DB_PIXEL_U16: case DB_PIXEL_HALF: return 2;
  case DB_PIXEL_FLOAT: return 4;
  }
  return 0;
}

const char *db_pixel_type_name(db_pixel_type t) {
  switch (t) {
  case DB_PIXEL_U8: return "uint8";
  case DB_PIXEL_U16: return "uint16";
  case DB_PIXEL_HALF: return "half";
  case DB_PIXEL_FLOAT: return "float";
  }
  return "unknown";
}

daybake_status db_image_write_atomic(const char *path, const db_image *images, int count, const char *compression,
                                     db_image_loader loader, void *loader_ctx, daybake_error *err) {
  if (count < 1) return fail(err, DAYBAKE_E_INTERNAL, std::string(path) + ": no subimages to write");
  db_tempfile tmp;
  daybake_status st = db_temp_open(path, &tmp, err);
  if (st != DAYBAKE_OK) return st;
  const char *dot = std::strrchr(path, '.');
  if (count == 1 && dot && (!strcasecmp(dot, ".tif") || !strcasecmp(dot, ".tiff"))) {
    /* GDAL writes by name: given the temp file's descriptor as /proc/self/fd/N, it writes the
     * file db_temp_open created and no name anyone could plant a link at. */
    char fd_path[64];
    std::snprintf(fd_path, sizeof fd_path, "/proc/self/fd/%d", tmp.fd);
    st = db_gdal_write_tiff(fd_path, images, err);
    if (st != DAYBAKE_OK) {
      db_fail_prefix(err, st, "%s: ", path);
      db_temp_discard(&tmp);
      return st;
    }
    return db_temp_commit(&tmp, path, err);
  }
  std::FILE *f = fdopen(tmp.fd, "w+b");
  if (!f) {
    db_temp_discard(&tmp);
    return fail(err, DAYBAKE_E_IO, std::string(path) + ": cannot open the temp file: " + std::strerror(errno));
  }
  tmp.fd = -1; // f owns it now
  try {
    OIIO::Filesystem::IOFile proxy(f, OIIO::Filesystem::IOProxy::Write);
    st = write_images(path, tmp.path, &proxy, images, count, compression, loader, loader_ctx, err);
  } catch (const std::exception &e) {
    st = fail(err, DAYBAKE_E_IO, std::string(tmp.path) + ": OpenImageIO: " + e.what());
  } catch (...) {
    st = fail(err, DAYBAKE_E_IO, std::string(tmp.path) + ": OpenImageIO: unknown exception");
  }
  bool flushed = std::fflush(f) == 0;
  int e = errno;
  bool closed = std::fclose(f) == 0;
  if (st == DAYBAKE_OK && (!flushed || !closed)) {
    st = fail(err, DAYBAKE_E_IO, std::string(path) + ": write failed: " + std::strerror(closed ? e : errno));
  }
  if (st != DAYBAKE_OK) {
    db_temp_discard(&tmp);
    return st;
  }
  return db_temp_commit(&tmp, path, err);
}

struct db_image_stream {
  db_tempfile tmp;
  std::string path;
  std::FILE *f = nullptr;
  std::unique_ptr<OIIO::Filesystem::IOFile> proxy;
  std::unique_ptr<OIIO::ImageOutput> out;
  db_gdal_tiff *tiff = nullptr;
  OIIO::TypeDesc type;
  size_t row_bytes = 0;
  int height = 0, y = 0;
};

namespace {

// Closes what is open; the temp file stays for the caller to commit or discard. Returns false when
// closing or flushing failed (msg says why).
bool stream_close(db_image_stream *s, std::string &msg) {
  bool ok = true;
  if (s->out) {
    if (!s->out->close()) { ok = false; msg = s->out->geterror(); }
    s->out.reset();
  }
  s->proxy.reset();
  if (s->f) {
    bool flushed = std::fflush(s->f) == 0;
    int e = errno;
    bool closed = std::fclose(s->f) == 0;
    if (ok && (!flushed || !closed)) { ok = false; msg = std::strerror(closed ? e : errno); }
    s->f = nullptr;
  }
  return ok;
}

}  // namespace

daybake_status db_image_stream_open(const char *path, const db_image *im, const char *compression,
                                    db_image_stream **out, daybake_error *err) {
  *out = nullptr;
  db_image_stream *s = nullptr;
  try {
    s = new db_image_stream();
  } catch (...) {
    return fail(err, DAYBAKE_E_NOMEM, std::string(path) + ": out of memory");
  }
  s->path = path;
  s->type = to_typedesc(im->type);
  s->height = im->height;
  s->row_bytes = (size_t)im->width * (size_t)im->channels * db_pixel_type_size(im->type);
  daybake_status st = db_temp_open(path, &s->tmp, err);
  if (st != DAYBAKE_OK) { delete s; return st; }
  const char *dot = std::strrchr(path, '.');
  if (dot && (!strcasecmp(dot, ".tif") || !strcasecmp(dot, ".tiff"))) {
    char fd_path[64]; // as db_image_write_atomic: GDAL writes the temp file through its descriptor
    std::snprintf(fd_path, sizeof fd_path, "/proc/self/fd/%d", s->tmp.fd);
    st = db_gdal_tiff_open(fd_path, im, &s->tiff, err);
    if (st != DAYBAKE_OK) {
      db_fail_prefix(err, st, "%s: ", path);
      db_image_stream_discard(s);
      return st;
    }
    *out = s;
    return DAYBAKE_OK;
  }
  if (!(s->f = fdopen(s->tmp.fd, "w+b"))) {
    db_image_stream_discard(s);
    return fail(err, DAYBAKE_E_IO, std::string(path) + ": cannot open the temp file: " + std::strerror(errno));
  }
  s->tmp.fd = -1; // f owns it now
  try {
    s->proxy.reset(new OIIO::Filesystem::IOFile(s->f, OIIO::Filesystem::IOProxy::Write));
    auto o = OIIO::ImageOutput::create(path);
    if (!o) {
      st = fail(err, DAYBAKE_E_UNSUPPORTED, std::string(path) + ": no OpenImageIO writer for this extension: " + OIIO::geterror());
    } else if (!o->supports("ioproxy") || !o->set_ioproxy(s->proxy.get())) {
      st = fail(err, DAYBAKE_E_UNSUPPORTED, std::string(path) + ": this OpenImageIO cannot write the format to an open file");
    } else {
      OIIO::ImageSpec spec = make_spec(*im, compression, std::strcmp(o->format_name(), "png") == 0);
      if (!o->open(s->tmp.path, spec))
        st = fail(err, DAYBAKE_E_IO, std::string(s->tmp.path) + ": cannot open for writing: " + o->geterror());
      else
        s->out = std::move(o);
    }
  } catch (const std::exception &e) {
    st = fail(err, DAYBAKE_E_IO, std::string(s->tmp.path) + ": OpenImageIO: " + e.what());
  } catch (...) {
    st = fail(err, DAYBAKE_E_IO, std::string(s->tmp.path) + ": OpenImageIO: unknown exception");
  }
  if (st != DAYBAKE_OK) {
    db_image_stream_discard(s);
    return st;
  }
  *out = s;
  return DAYBAKE_OK;
}

daybake_status db_image_stream_rows(db_image_stream *s, const void *pixels, int rows, daybake_error *err) {
  if (rows < 0 || s->y + rows > s->height)
    return fail(err, DAYBAKE_E_INTERNAL, s->path + ": rows " + std::to_string(s->y) + ".." + std::to_string(s->y + rows) +
                                             " of a " + std::to_string(s->height) + "-row image");
  if (s->tiff) {
    daybake_status st = db_gdal_tiff_rows(s->tiff, pixels, rows, err);
    if (st != DAYBAKE_OK) return db_fail_prefix(err, st, "%s: ", s->path.c_str());
    s->y += rows;
    return DAYBAKE_OK;
  }
  try {
    if (rows && !s->out->write_scanlines(s->y, s->y + rows, 0, s->type, pixels))
      return fail(err, DAYBAKE_E_IO, s->path + ": write failed: " + s->out->geterror());
  } catch (const std::exception &e) {
    return fail(err, DAYBAKE_E_IO, s->path + ": OpenImageIO: " + e.what());
  } catch (...) {
    return fail(err, DAYBAKE_E_IO, s->path + ": OpenImageIO: unknown exception");
  }
  s->y += rows;
  return DAYBAKE_OK;
}

daybake_status db_image_stream_commit(db_image_stream *s, daybake_error *err) {
  daybake_status st = DAYBAKE_OK;
  if (s->y != s->height)
    st = fail(err, DAYBAKE_E_INTERNAL, s->path + ": " + std::to_string(s->y) + " of " + std::to_string(s->height) +
                                           " rows written");
  if (s->tiff) {
    st = db_gdal_tiff_close(s->tiff, st, err);
    s->tiff = nullptr;
    if (st != DAYBAKE_OK) db_fail_prefix(err, st, "%s: ", s->path.c_str());
  } else {
    std::string msg;
    bool ok = true;
    try {
      ok = stream_close(s, msg);
    } catch (...) {
      ok = false;
      msg = "OpenImageIO: exception while closing";
    }
    if (!ok && st == DAYBAKE_OK) st = fail(err, DAYBAKE_E_IO, s->path + ": close failed: " + msg);
  }
  if (st == DAYBAKE_OK) st = db_temp_commit(&s->tmp, s->path.c_str(), err);
  else db_temp_discard(&s->tmp);
  delete s;
  return st;
}

void db_image_stream_discard(db_image_stream *s) {
  if (!s) return;
  if (s->tiff) db_gdal_tiff_close(s->tiff, DAYBAKE_E_INTERNAL, nullptr);
  s->tiff = nullptr;
  std::string msg;
  try {
    stream_close(s, msg);
  } catch (...) {
  }
  db_temp_discard(&s->tmp);
  delete s;
}

daybake_status db_image_read(const char *path, db_image_visitor visit, void *ctx, daybake_error *err) {
  return db_image_read_fd(path, -1, 0, visit, ctx, err);
}

daybake_status db_image_read_fd(const char *path, int fd, long long max_samples, db_image_visitor visit, void *ctx,
                                daybake_error *err) {
  try {
    return read_images(path, fd, max_samples, visit, nullptr, ctx, err);
  } catch (const std::exception &e) {
    return fail(err, DAYBAKE_E_IO, std::string(path) + ": OpenImageIO: " + e.what());
  } catch (...) {
    return fail(err, DAYBAKE_E_IO, std::string(path) + ": OpenImageIO: unknown exception");
  }
}

daybake_status db_image_read_rows_fd(const char *path, int fd, long long max_samples, db_image_rows_visitor visit,
                                    void *ctx, daybake_error *err) {
  try {
    return read_images(path, fd, max_samples, nullptr, visit, ctx, err);
  } catch (const std::exception &e) {
    return fail(err, DAYBAKE_E_IO, std::string(path) + ": OpenImageIO: " + e.what());
  } catch (...) {
    return fail(err, DAYBAKE_E_IO, std::string(path) + ": OpenImageIO: unknown exception");
  }
}

int db_image_format_supported(const char *path) {
  try {
    auto out = OIIO::ImageOutput::create(path);
    return out ? 1 : 0;
  } catch (...) {
    return 0;
  }
}

}  // extern "C"
