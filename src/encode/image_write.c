/* daybake_image_write and daybake_file_write (daybake/encode.h): one image, or one file of bytes,
 * written safely outside any sink, for programs on the public API (`daybake shade`, the bench's
 * reports). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "encode/oiio_image.h"
#include "encode/quantize.h"

daybake_status daybake_image_write(const char *path, const float *pixels, int width, int height, int channels,
                                   const daybake_image_write_options *opt_in, daybake_error *err) {
  daybake_image_write_options opt = {0};
  if (opt_in) opt = *opt_in;
  if (!path || !pixels || width < 1 || height < 1 || (channels != 1 && channels != 3 && channels != 4))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: no pixels, or %d x %d x %d is not an image", path ? path : "(no path)",
                   width, height, channels);
  int exr = db_has_ext(path, ".exr");
  if (!exr && !db_has_ext(path, ".png") && !db_has_ext(path, ".tif") && !db_has_ext(path, ".tiff"))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: the extension must be .png, .tif, .tiff or .exr", path);
  int bits = opt.bits ? opt.bits : (exr ? 32 : 16);
  if (exr ? (bits != 16 && bits != 32) : (bits != 8 && bits != 16))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: %d bits are not available for this format", path, bits);
  if (opt.nattrs < 0 || (opt.nattrs > 0 && !opt.attrs))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: %d attributes without a list", path, opt.nattrs);
  size_t n = (size_t)width * (size_t)height * (size_t)channels;
  db_image_attr *attrs = opt.nattrs ? db_calloc((size_t)opt.nattrs, sizeof *attrs, err) : NULL;
  void *stored = bits == 32 ? NULL : db_alloc(n, bits == 8 ? 1 : 2, err);
  if ((opt.nattrs && !attrs) || (bits != 32 && !stored)) { free(attrs); free(stored); return DAYBAKE_E_NOMEM; }
  for (int i = 0; i < opt.nattrs; i++) {
    attrs[i].name = opt.attrs[i].name;
    attrs[i].kind = opt.attrs[i].text ? DB_ATTR_TEXT : DB_ATTR_FLOAT;
    attrs[i].text = opt.attrs[i].text;
    attrs[i].fvalue = opt.attrs[i].number;
  }
  db_image im = {0};
  im.width = width;
  im.height = height;
  im.channels = channels;
  if (bits == 8) { db_quantize_u8(pixels, n, stored); im.type = DB_PIXEL_U8; }
  else if (bits == 16 && !exr) { db_quantize_u16(pixels, n, stored); im.type = DB_PIXEL_U16; }
  else if (bits == 16) { db_quantize_half(pixels, n, stored); im.type = DB_PIXEL_HALF; }
  else im.type = DB_PIXEL_FLOAT;
  im.pixels = stored ? stored : (const void *)pixels;
  im.attrs = attrs;
  im.nattrs = opt.nattrs;
  im.geo = opt.geo;
  daybake_status s = opt.make_folders ? db_mkdir_parents(path, err) : DAYBAKE_OK;
  if (s == DAYBAKE_OK) s = db_image_write_atomic(path, &im, 1, exr ? "zip" : NULL, NULL, NULL, err);
  free(attrs);
  free(stored);
  return s;
}

daybake_status daybake_file_write(const char *path, const void *data, size_t size, daybake_error *err) {
  if (!path || (!data && size)) return db_fail(err, DAYBAKE_E_INVALID, "file write: no path or no data");
  return db_write_file_atomic(path, data, size, err);
}
