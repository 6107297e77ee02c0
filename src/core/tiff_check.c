/* TIFF files checked block by block before their image is allocated: heightmaps (both readers), and
 * every subimage of the frames verify and merge decode (src/encode/oiio_image.cpp's reader). A
 * 509-byte TIFF declaring 64772 x 4100 samples (within the sample limit) in deflate strips of 12
 * bytes had the heightmap loader allocate and decode ~1 GB (tests/fuzz/corpus/heightmap); a 10 KB
 * frame whose strips all share one deflate stream had verify decode 1 GiB. The strips or tiles a read touches are
 * taken from GDAL's GTiff driver (the band's TIFF metadata domain: BLOCK_OFFSET_x_y and
 * BLOCK_SIZE_x_y, read through libtiff's on-demand strile arrays, so no whole array is loaded;
 * the dataset's COMPRESSION in IMAGE_STRUCTURE), not from a TIFF parser of daybake's own. Each
 * block stored must lie within the file, and its declared decoded size must be reachable from its
 * stored bytes: uncompressed, stored >= decoded; compressed, decoded <= stored x the codec's
 * maximum expansion (below), and so for the blocks together against the file's size (blocks may
 * share bytes). A block of byte count 0 is absent: GDAL writes those for empty blocks of
 * SPARSE_OK=TRUE files and reads them as the nodata value (or 0) without touching the file, so
 * they pass; what they cost is a fill, bounded like every read by the image size limit. (Under
 * OpenImageIO, whose libtiff refuses them after the image is allocated, they are refused first.) */
#define _GNU_SOURCE /* struct stat64, GDAL's VSIStatBufL, under -std=c11 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal.h>

#include "core/gdal_errors.h"
#include "core/internal.h"
#include "core/tiff_check.h"

/* Most bytes one stored byte of each codec can decode to (GDAL's COMPRESSION names). Codecs not
 * listed (JPEG, whose arithmetic coding spends far less than a bit on a constant 8x8 block; LERC,
 * which stores a constant tile of any size in a fixed header; WebP lossless and JPEG XL, whose
 * one-symbol prefix codes cost 0 bits; CCITT, JBIG, PixarLog, SGILog; a code GDAL does not name)
 * have no useful bound: their blocks are only checked to lie within the file. */
static const struct { const char *name; double ratio; } codecs[] = {
  /* one byte n in -127..-1 and the byte to repeat 1 - n <= 128 times: 2 bytes -> 128 */
  {"PACKBITS", 64},
  /* zlib's documented maximum: a 258-byte match in 2 bits, 1032:1 (libdeflate writes the same
   * format); zlib's header and checksum only lower it */
  {"DEFLATE", 1032},
  /* libtiff's decoder adds a table entry per code, at most 5119 (CSIZE with LZW_COMPAT) before it
   * refuses the strip or a clear code restarts the table; an entry's string is at most one byte
   * longer than any before it, and codes widen from 9 to 12 bits as the table grows (254 of 9
   * bits, 512 of 10, 1024 of 11, the rest 12): at most ~1700 bytes per stored byte. */
  {"LZW", 2048},
  /* a zstd block decodes to at most 128 KiB; an RLE block does that from a 3-byte header and 1
   * byte, 32768:1, and no block is smaller */
  {"ZSTD", 32768},
  /* LZMA codes a 273-byte repeat of the last match in 14 binary decisions of an adaptive range
   * coder whose 11-bit probabilities stop at 2017/2048 (0.022 bit each): ~7100:1; doubled here
   * for the range coder's rounding and LZMA2's chunk headers */
  {"LZMA", 16384},
};

/* Blocks the check visits for one read: one per 256 samples of the image size limit, at least
 * 2^20 (a 16384^2 map in 16 x 16 tiles). Each costs two metadata look-ups (about a microsecond
 * together), so a hostile header declaring 2^31 one-row strips is refused instead of walked. */
#define MIN_CHECKED_BLOCKS (1LL << 20)

static double parse_u64(const char *s) { return s ? (double)strtoull(s, NULL, 10) : -1.0; }

daybake_status db_tiff_check_blocks(GDALDatasetH ds, const char *what, const char *path, int band, int oiio, int row0,
                                    int rows, long long max_samples, daybake_error *err) {
  GDALDriverH drv = GDALGetDatasetDriver(ds);
  const char *dname = drv ? GDALGetDriverShortName(drv) : NULL;
  if (!dname || strcmp(dname, "GTiff") != 0) return DAYBAKE_OK;
  const int W = GDALGetRasterXSize(ds), H = GDALGetRasterYSize(ds), nb = GDALGetRasterCount(ds);
  if (W < 1 || H < 1 || band < 1 || band > nb) return DAYBAKE_OK; /* the reader refuses these itself */
  if (rows < 0) { row0 = 0; rows = H; }
  if (rows == 0 || row0 < 0 || row0 + (long long)rows > H) return DAYBAKE_OK;
  GDALRasterBandH b = GDALGetRasterBand(ds, band);
  int bw = 0, bh = 0;
  GDALGetBlockSize(b, &bw, &bh);
  if (bw < 1 || bh < 1) return db_fail(err, DAYBAKE_E_FORMAT, "%s '%s': TIFF blocks of %d x %d samples", what, path, bw, bh);

  /* The file's size, by the name GDAL opened (path, or the /proc/self/fd/N a reader decodes
   * through); for a name that is not the file's (GTIFF_DIR:2:x.tif), the first of the dataset's
   * files (GDAL names the TIFF first, then .aux.xml, .msk). */
  VSIStatBufL vs;
  const char *opened = GDALGetDescription(ds);
  int have_size = opened && VSIStatExL(opened, &vs, VSI_STAT_SIZE_FLAG | VSI_STAT_NATURE_FLAG) == 0 && VSI_ISREG(vs.st_mode);
  if (!have_size) {
    char **files = GDALGetFileList(ds);
    have_size = files && files[0] && VSIStatExL(files[0], &vs, VSI_STAT_SIZE_FLAG) == 0;
    CSLDestroy(files);
  }
  if (!have_size) return db_fail(err, DAYBAKE_E_IO, "%s '%s': cannot read the TIFF's size to check its blocks", what, path);
  const double fsize = (double)vs.st_size;

  const char *comp = GDALGetMetadataItem(ds, "COMPRESSION", "IMAGE_STRUCTURE");
  int uncompressed = !comp || !strcmp(comp, "NONE");
  double ratio = uncompressed ? 1.0 : 0.0; /* 0: no bound known */
  for (size_t i = 0; !uncompressed && i < sizeof codecs / sizeof codecs[0]; i++)
    if (!strcmp(comp, codecs[i].name)) ratio = codecs[i].ratio;
  /* Uncompressed YCbCr may be stored subsampled (fewer bytes than the samples GDAL returns). */
  const char *space = GDALGetMetadataItem(ds, "SOURCE_COLOR_SPACE", "IMAGE_STRUCTURE");
  if (uncompressed && space && !strcmp(space, "YCbCr")) ratio = 0.0;
  const char *il = GDALGetMetadataItem(ds, "INTERLEAVE", "IMAGE_STRUCTURE");
  const int separate = nb > 1 && il && !strcmp(il, "BAND");
  /* Decoded bytes of one block row, as libtiff sizes it: samples of a row (every band's when they
   * are interleaved) x bits per sample, rounded up to bytes. */
  const char *nbits = GDALGetMetadataItem(b, "NBITS", "IMAGE_STRUCTURE");
  int bits = nbits ? atoi(nbits) : 0;
  if (bits < 1 || bits > 128) bits = GDALGetDataTypeSizeBits(GDALGetRasterDataType(b));
  const double row_bytes = ceil((double)bw * (separate ? 1 : nb) * bits / 8);

  /* GDAL reads a band stored as one uncompressed strip that libtiff does not chop into strips of
   * a few rows (bands stored apart; more rows than libtiff chops) as blocks of one row, its "split
   * band" mode, and then maps those rows' BLOCK_ metadata onto the TIFF's strips by number, which
   * do not match (row 1 of band 1 is the strip of band 2). Such a band is seen by its row 0's
   * byte count, the whole strip's; it is checked as the one strip it is. (A band other than the
   * first maps to no strip there and passes.) */
  if (uncompressed && bh == 1 && H > 1 && W <= bw) {
    double count = parse_u64(GDALGetMetadataItem(b, "BLOCK_SIZE_0_0", "TIFF"));
    if (count >= 2 * row_bytes) {
      double offset = parse_u64(GDALGetMetadataItem(b, "BLOCK_OFFSET_0_0", "TIFF"));
      if (offset < 0 || offset > fsize || count > fsize - offset)
        return db_fail(err, DAYBAKE_E_FORMAT,
                       "%s '%s': the TIFF strip of band %d declares %.0f bytes at byte %.0f, past the end "
                       "of the %.0f-byte file (truncated or corrupt)", what, path, band, count, offset, fsize);
      if (count < row_bytes * H)
        return db_fail(err, DAYBAKE_E_FORMAT,
                       "%s '%s': the uncompressed TIFF strip of band %d stores %.0f bytes, less than the "
                       "%.0f bytes of its %d x %d samples (truncated or corrupt)", what, path, band, count, row_bytes * H, W, H);
      return DAYBAKE_OK;
    }
  }

  const int first = oiio && separate ? 1 : band, last = oiio && separate ? nb : band;
  const long long nbx = ((long long)W + bw - 1) / bw, by0 = row0 / bh, by1 = ((long long)row0 + rows - 1) / bh;
  const long long blocks = nbx * (by1 - by0 + 1) * (last - first + 1);
  long long limit = max_samples > 0 ? max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  long long cap = limit / 256 > MIN_CHECKED_BLOCKS ? limit / 256 : MIN_CHECKED_BLOCKS;
  if (blocks > cap)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "%s '%s' declares %lld TIFF blocks of %d x %d samples for %d x %d samples, more than the "
                   "%lld blocks daybake checks (one per 256 samples of the image size limit; raise it with --max-image-samples)",
                   what, path, blocks, bw, bh, W, rows, cap);

  const char *cname = uncompressed ? "uncompressed" : comp;
  double total = 0;
  for (int bi = first; bi <= last; bi++) {
    GDALRasterBandH bb = GDALGetRasterBand(ds, bi);
    for (long long by = by0; by <= by1; by++) {
      /* libtiff sizes a strip by its rows: the last strip holds what remains of the image */
      const long long brows = (by + 1) * bh <= H ? bh : H - by * bh;
      const double decoded = row_bytes * (double)brows;
      for (long long bx = 0; bx < nbx; bx++) {
        char key[64];
        snprintf(key, sizeof key, "BLOCK_SIZE_%lld_%lld", bx, by);
        double count = parse_u64(GDALGetMetadataItem(bb, key, "TIFF"));
        if (count <= 0 && oiio) /* libtiff, under OpenImageIO, refuses a strip or tile of 0 bytes */
          return db_fail(err, DAYBAKE_E_FORMAT,
                         "%s '%s': TIFF block (%lld, %lld) of band %d is absent (byte count 0, as GDAL writes "
                         "empty blocks of SPARSE_OK files), which OpenImageIO cannot read: write every block (gdal_translate "
                         "without -co SPARSE_OK=TRUE)%s", what, path, bx, by, bi,
                         strncmp(what, "terrain", 7) ? "" : " or georeference the file so that GDAL reads it");
        if (count <= 0) continue; /* absent: GDAL reads it as nodata, see above */
        snprintf(key, sizeof key, "BLOCK_OFFSET_%lld_%lld", bx, by);
        double offset = parse_u64(GDALGetMetadataItem(bb, key, "TIFF"));
        if (offset < 0 || offset > fsize || count > fsize - offset)
          return db_fail(err, DAYBAKE_E_FORMAT,
                         "%s '%s': TIFF block (%lld, %lld) of band %d declares %.0f bytes at byte %.0f, past "
                         "the end of the %.0f-byte file (truncated or corrupt)", what, path, bx, by, bi, count, offset, fsize);
        if (ratio > 0 && decoded > ratio * count) {
          if (uncompressed)
            return db_fail(err, DAYBAKE_E_FORMAT,
                           "%s '%s': uncompressed TIFF block (%lld, %lld) of band %d stores %.0f bytes, less "
                           "than the %.0f bytes of its %d x %lld samples (truncated or corrupt)",
                           what, path, bx, by, bi, count, decoded, bw, brows);
          return db_fail(err, DAYBAKE_E_FORMAT,
                         "%s '%s': %s TIFF block (%lld, %lld) of band %d declares %.0f bytes (%d x %lld "
                         "samples) decoded from %.0f stored bytes, more than %s's maximum expansion of %.0f:1 allows (corrupt)",
                         what, path, cname, bx, by, bi, decoded, bw, brows, count, cname, ratio);
        }
        total += decoded;
      }
    }
  }
  if (ratio > 0 && total > ratio * fsize)
    return db_fail(err, DAYBAKE_E_FORMAT,
                   "%s '%s': its %s TIFF blocks declare %.0f decoded bytes from a %.0f-byte file, more than "
                   "%s%.0f:1 allows (blocks sharing their bytes: corrupt)", what, path, cname, total, fsize,
                   uncompressed ? "" : "its codec's maximum expansion of ", ratio);
  return DAYBAKE_OK;
}

/* Opens `name` (path, /proc/self/fd/N or GTIFF_DIR:k:either) with GDAL's GTiff driver alone and
 * checks its first band as OpenImageIO reads it. */
static daybake_status check_opened(const char *what, const char *path, const char *name, int dir, long long max_samples,
                                   daybake_error *err) {
  db_gdal_msgs msgs;
  db_gdal_begin(&msgs);
  static const char *const gtiff[] = {"GTiff", NULL};
  GDALDatasetH ds = GDALOpenEx(name, GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR, gtiff, NULL, NULL);
  daybake_status st;
  if (!ds && dir > 0)
    st = db_fail(err, DAYBAKE_E_FORMAT, "%s '%s' is a TIFF whose subimage %d GDAL cannot open to check its blocks: %s", what,
                 path, dir, db_gdal_text(&msgs));
  else if (!ds)
    st = db_fail(err, DAYBAKE_E_FORMAT, "%s '%s' is a TIFF that GDAL cannot open to check its blocks: %s", what, path,
                 db_gdal_text(&msgs));
  else {
    char label[96];
    if (dir > 0) snprintf(label, sizeof label, "subimage %d of %s", dir, what);
    st = db_tiff_check_blocks(ds, dir > 0 ? label : what, path, 1, 1, 0, -1, max_samples, err); /* as OpenImageIO reads it */
    GDALClose(ds);
  }
  db_gdal_end();
  return st;
}

daybake_status db_tiff_check_file(const char *what, const char *path, int fd, int dir, long long max_samples,
                                  daybake_error *err) {
  unsigned char m[4];
  ssize_t n;
  if (fd >= 0) {
    n = pread(fd, m, 4, 0);
  } else {
    daybake_error ignored;
    if (db_open_regular(path, 0, 0, &fd, NULL, &ignored) != DAYBAKE_OK) return DAYBAKE_OK; /* the reader says why */
    n = read(fd, m, 4);
    close(fd);
    fd = -1;
  }
  if (n != 4 || !(!memcmp(m, "II*\0", 4) || !memcmp(m, "MM\0*", 4) || !memcmp(m, "II+\0", 4) || !memcmp(m, "MM\0+", 4)))
    return DAYBAKE_OK;
  if (dir < 0) dir = 0;
  /* Through the caller's descriptor when it has one, so the file checked is the file it decodes;
   * directory dir + 1 of GDAL's 1-based GTIFF_DIR syntax for a later subimage. */
  char file[32], name[8400];
  snprintf(file, sizeof file, "/proc/self/fd/%d", fd);
  const char *base = fd >= 0 ? file : path;
  int len = dir > 0 ? snprintf(name, sizeof name, "GTIFF_DIR:%d:%s", dir + 1, base) : snprintf(name, sizeof name, "%s", base);
  if (len < 0 || (size_t)len >= sizeof name)
    return db_fail(err, DAYBAKE_E_INVALID, "%s '%s': path too long to check the TIFF's blocks", what, path);
  return check_opened(what, path, name, dir, max_samples, err);
}
