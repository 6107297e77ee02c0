/* C interface to the OpenImageIO adapter that reads a heightmap image's first channel in its
 * native sample type (so 16-bit values stay 0..65535 instead of being normalised to [0, 1]). */
#ifndef DAYBAKE_TERRAIN_OIIO_HEIGHTMAP_H
#define DAYBAKE_TERRAIN_OIIO_HEIGHTMAP_H

#include <stddef.h>
#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sample types a first channel can arrive in; half is widened to float (exactly). */
typedef enum terrain_sample_type {
  TERRAIN_SAMPLE_U8, TERRAIN_SAMPLE_I8, TERRAIN_SAMPLE_U16, TERRAIN_SAMPLE_I16,
  TERRAIN_SAMPLE_U32, TERRAIN_SAMPLE_I32, TERRAIN_SAMPLE_U64, TERRAIN_SAMPLE_I64,
  TERRAIN_SAMPLE_F32, TERRAIN_SAMPLE_F64
} terrain_sample_type;

typedef struct terrain_image {
  int width, height;        /* samples; both >= 1 on success */
  int channels;             /* channels in the file (only the first is read) */
  terrain_sample_type type; /* type of data[] */
  char format[32];          /* OIIO's name of the file format ("png", "tiff", "openexr") */
  char type_name[16];       /* OIIO's name of the file's sample type ("uint16", "half") */
  void *data;               /* width*height samples, row-major, row 0 first (north); malloc'd */
} terrain_image;

/* Reads subimage 0, channel 0 of `path`. Errors name the file: DAYBAKE_E_IO when it cannot be
 * opened for reading or is not a regular file, DAYBAKE_E_FORMAT when OIIO does not understand it
 * or it has no samples or (a TIFF) blocks that cannot hold them (db_tiff_check_file, before
 * the image is allocated), DAYBAKE_E_INVALID when its header declares more than max_samples
 * (0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT) width x height samples. */
daybake_status terrain_image_read_first_channel(const char *path, long long max_samples, terrain_image *img,
                                                daybake_error *err);

/* Size in bytes of one sample of `type`. */
size_t terrain_sample_size(terrain_sample_type type);

/* Frees data and zeroes the struct. */
void terrain_image_free(terrain_image *img);

#ifdef __cplusplus
}
#endif
#endif
