/* encode: the video sink leaves FFmpeg's process-wide log callback to the host. A host callback
 * installed before a video is written still receives FFmpeg's messages during and after it, and
 * daybake_ffmpeg_log_capture is the only call that replaces it. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <libavutil/log.h>

#include "daybake/video.h"
#include "test.h"

static int host_calls, host_probe;

static void host_log(void *avcl, int level, const char *fmt, va_list ap) {
  (void)avcl;
  (void)level;
  host_calls++;
  if (!strcmp(fmt, "host probe\n")) host_probe++;
  (void)ap;
}

static daybake_status write_video(const char *path, daybake_error *err) {
  daybake_video_options vo = {0};
  vo.path = path;
  vo.fps = 24;
  vo.crf = -1;
  daybake_sink *sink = NULL;
  daybake_status s = daybake_sink_video_open(&vo, &sink, err);
  if (s != DAYBAKE_OK) return s;
  enum { W = 32, H = 32 };
  static float px[W * H];
  for (int f = 0; s == DAYBAKE_OK && f < 3; f++) {
    for (int i = 0; i < W * H; i++) px[i] = (float)((i + 7 * f) % W) / W;
    daybake_frame fr;
    memset(&fr, 0, sizeof fr);
    fr.info.index = f;
    fr.width = W;
    fr.height = H;
    fr.channels = 1;
    fr.pixels = px;
    s = daybake_sink_add_frame(sink, &fr, NULL, err);
  }
  if (s == DAYBAKE_OK) s = daybake_sink_finish(sink, err);
  else daybake_sink_abort(sink);
  daybake_sink_free(sink);
  return s;
}

int main(void) {
  const char *dir = test_tmpdir("encode_video_log");
  char path[4200];
  daybake_error err;
  av_log_set_callback(host_log);
  snprintf(path, sizeof path, "%s/a.mp4", dir);
  CHECK_OK(write_video(path, &err), &err);
  int during = host_calls;
  av_log(NULL, AV_LOG_ERROR, "host probe\n");
  CHECK_MSG(host_probe == 1, "the host's av_log callback was replaced by writing a video");
  CHECK_MSG(during > 0, "FFmpeg's messages while writing a video did not reach the host's callback");

  /* handed to daybake: the host's callback no longer sees FFmpeg's messages */
  daybake_ffmpeg_log_capture(1);
  host_calls = 0;
  snprintf(path, sizeof path, "%s/b.mp4", dir);
  CHECK_OK(write_video(path, &err), &err);
  av_log(NULL, AV_LOG_ERROR, "host probe\n");
  CHECK(host_calls == 0 && host_probe == 1);
  daybake_ffmpeg_log_capture(0);
  return test_done();
}
