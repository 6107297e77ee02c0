/* Pieces every frame sink shares: frame validation, the colour conversion applied to a copy of
 * each frame and the per-image metadata list. */
#ifndef DAYBAKE_ENCODE_INTERNAL_H
#define DAYBAKE_ENCODE_INTERNAL_H

#include <stddef.h>
#include "daybake/color.h"
#include "daybake/encode.h"
#include "encode/oiio_image.h"

/* A sink's conversion from the working space (lin_rec709) to its output space; proc is NULL when
 * the sink was given no config (no conversion, as encode.h promises) or the conversion is a no-op. */
typedef struct db_sink_color {
  daybake_color_processor *proc;
  char space[128];       /* the output colour space's name, for metadata */
  float *scratch;        /* converted copy of the current frame */
  size_t scratch_count;
  double seconds;        /* spent converting, by the calls that use the scratch or convert in place */
} db_sink_color;

daybake_status db_sink_color_open(db_sink_color *c, const daybake_color_config *cfg, const char *space,
                                  const char *default_space, const char *sink_name, daybake_error *err);
/* *px = the frame's pixels in the output space: frame->pixels itself without a processor, else a
 * converted copy owned by c (valid until the next call). */
daybake_status db_sink_color_apply(db_sink_color *c, const daybake_frame *frame, const float **px,
                                   daybake_error *err);
/* *px = the frame's pixels in the output space, for sinks that convert several frames at once:
 * frame->pixels without a processor, else a converted copy in *owned (free it); c is not modified.
 * Adds the time spent to *seconds. */
daybake_status db_sink_color_apply_copy(const db_sink_color *c, const daybake_frame *frame, const float **px,
                                        float **owned, double *seconds, daybake_error *err);
/* Monotonic seconds, for the sinks' colour timings. */
double db_sink_clock(void);
/* Converts `count` pixels of `channels` in place (no-op without a processor). */
daybake_status db_sink_color_apply_inplace(db_sink_color *c, float *pixels, size_t count, int channels,
                                           daybake_error *err);
void db_sink_color_close(db_sink_color *c);

/* Rejects a frame that cannot be right (size, channels, pixels), naming the sink and frame. */
daybake_status db_frame_check(const daybake_frame *frame, const char *sink_name, daybake_error *err);

/* The metadata every written image carries (frame index, times, sun angles, colour space). */
#define DB_FRAME_ATTRS 8
int db_frame_attrs(const daybake_frame_info *info, const char *colorspace, db_image_attr attrs[DB_FRAME_ATTRS]);

#endif
