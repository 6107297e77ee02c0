/* The frame-sink front end: a sink is an ops table plus its state, so the bake loop treats
 * images, video, texture arrays and stacks alike. */
#include <stdlib.h>

#include "core/internal.h"
#include "daybake/encode.h"

struct daybake_sink {
  const daybake_sink_ops *ops;
  void *self;
  int done; /* finished or aborted: later calls are no-ops */
};

daybake_sink *daybake_sink_new(const daybake_sink_ops *ops, void *self, daybake_error *err) {
  daybake_sink *s = db_calloc(1, sizeof *s, err);
  if (!s) return NULL;
  s->ops = ops;
  s->self = self;
  return s;
}

daybake_status daybake_sink_add_frame(daybake_sink *sink, const daybake_frame *frame,
                                      daybake_frame_record *record, daybake_error *err) {
  if (sink->done) return db_fail(err, DAYBAKE_E_INTERNAL, "%s: frame sent after finish", sink->ops->name);
  if (record) { record->file[0] = 0; record->checksum[0] = 0; }
  return sink->ops->add_frame(sink->self, frame, record, err);
}

daybake_status daybake_sink_add_rows(daybake_sink *sink, const daybake_frame *frame, int y0, int rows,
                                     const float *pixels, daybake_error *err) {
  if (sink->done) return db_fail(err, DAYBAKE_E_INTERNAL, "%s: rows sent after finish", sink->ops->name);
  if (!sink->ops->add_rows) return db_fail(err, DAYBAKE_E_INTERNAL, "%s: takes whole frames only", sink->ops->name);
  return sink->ops->add_rows(sink->self, frame, y0, rows, pixels, err);
}

int daybake_sink_takes_rows(const daybake_sink *sink) { return sink->ops->add_rows != NULL; }

daybake_status daybake_sink_finish(daybake_sink *sink, daybake_error *err) {
  if (sink->done) return DAYBAKE_OK;
  sink->done = 1;
  return sink->ops->finish ? sink->ops->finish(sink->self, err) : DAYBAKE_OK;
}

void daybake_sink_abort(daybake_sink *sink) {
  if (!sink || sink->done) return;
  sink->done = 1;
  if (sink->ops->abort) sink->ops->abort(sink->self);
}

void daybake_sink_free(daybake_sink *sink) {
  if (!sink) return;
  if (sink->ops->destroy) sink->ops->destroy(sink->self);
  free(sink);
}

const char *daybake_sink_name(const daybake_sink *sink) { return sink->ops->name; }

int daybake_sink_concurrent(const daybake_sink *sink) { return sink->ops->concurrent; }

double daybake_sink_color_seconds(const daybake_sink *sink) {
  return sink->ops->color_seconds ? sink->ops->color_seconds(sink->self) : 0.0;
}

const char *daybake_sink_abort_note(const daybake_sink *sink) {
  const char *n = sink->ops->abort_note ? sink->ops->abort_note(sink->self) : NULL;
  return n ? n : "";
}
