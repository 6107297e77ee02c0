/* Frame checksums (checksum.c): XXH3-128 of the stored samples, the definition in encode.h, computed
 * by the sinks as they write and by verify as it re-decodes. */
#ifndef DAYBAKE_MANIFEST_CHECKSUM_H
#define DAYBAKE_MANIFEST_CHECKSUM_H

#include <stddef.h>
#include "daybake/error.h"

/* XXH3-128 of `count` elements of `elem_size` bytes as stored little-endian, whatever the host
 * byte order. */
void db_checksum_pixels(const void *data, size_t count, size_t elem_size, char hex[33]);

/* The same checksum over pixels that come in pieces (rows of a frame, in order): the digest of
 * the concatenation, so a frame written strip by strip gets the checksum of the whole frame. */
typedef struct db_checksum_stream db_checksum_stream;
db_checksum_stream *db_checksum_stream_new(void); /* NULL when out of memory */
void db_checksum_stream_add(db_checksum_stream *cs, const void *data, size_t count, size_t elem_size);
/* Writes the digest and frees cs. */
void db_checksum_stream_end(db_checksum_stream *cs, char hex[33]);
void db_checksum_stream_free(db_checksum_stream *cs);

/* daybake_checksum_image_file with verify's rules: nofollow refuses a symlink, max_samples bounds
 * each subimage (0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT), and an EXR part may have at most
 * DB_FRAME_MAX_CHANNELS channels. */
daybake_status db_checksum_image_file(const char *path, int nofollow, long long max_samples, char hex[33],
                                      daybake_error *err);

#endif
