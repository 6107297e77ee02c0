/* Preview video sink: scene-linear frames -> colour processor -> quantisation -> libswscale with
 * explicit BT.709 coefficients -> libavcodec (H.264, HEVC, FFV1, ProRes) -> libavformat (.mp4, .mkv,
 * .mov). The file is written to a temp file beside PATH (db_temp_open: a fresh name, O_EXCL and
 * O_NOFOLLOW) and renamed when complete, so a failure leaves nothing. libavformat opens files by
 * URL itself, and mp4's faststart reopens the URL for its second pass, so it is handed
 * /proc/self/fd/N of our descriptor: that names the inode we created, never a name in the output
 * folder someone could swap for a symlink (a custom AVIOContext would not cover the reopen). */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>

#include "core/internal.h"
#include "daybake/video.h"
#include "encode/encode_internal.h"
#include "encode/overlay.h"
#include "encode/quantize.h"

/* Default H.264/HEVC CRF, chosen by measurement (tests/encode/test_video_psnr.c, DAYBAKE_VIDEO_CRF_SWEEP=1):
 * slope-shaded, hard-shadowed lightmaps of the real Mont Blanc DEM (647x647, 10 frames, x264
 * medium) reach 36.2 dB PSNR at CRF 18, 39.7 dB at 14 and 41.4 dB (worst frame 40.1) at 12, so 12 is
 * the highest CRF that keeps every frame above 40 dB. Real terrain texture is what costs bits.
 * x265 (medium) on the same frames: 41.5 dB at CRF 12 but a worst frame of 39.6, 43.1 (41.2) at 10. */
#define VIDEO_DEFAULT_CRF 12
#define VIDEO_DEFAULT_CRF_HEVC 10
/* A fixed encoder thread count: x264/x265 output depends on the number of threads, and daybake's
 * output must not depend on the machine. */
#define VIDEO_ENCODER_THREADS 4

typedef enum video_codec { VC_H264, VC_HEVC, VC_FFV1, VC_PRORES } video_codec;

static const struct {
  const char *name, *encoder;
} codec_table[] = {{"h264", "libx264"}, {"hevc", "libx265"}, {"ffv1", "ffv1"}, {"prores", "prores_ks"}};

typedef struct video_sink {
  char *path;
  db_tempfile part; /* the file being written; its fd keeps the inode part_url names */
  char part_url[64];
  video_codec kind;
  const AVCodec *codec;
  const AVOutputFormat *ofmt;
  AVRational frame_rate;
  int crf;
  int64_t bitrate;
  char preset[32];
  int overlay;
  int max_size;                 /* longest side of the encoded picture; 0 = the frame size */
  double color_seconds;
  char abort_note[512];         /* what abort could not do, for the bake's message */
  daybake_color_config *own_color;
  daybake_color_processor *proc;
  char colorspace[128];
  enum AVColorPrimaries primaries;
  enum AVColorTransferCharacteristic transfer;

  /* Set up at the first frame, when the size is known. */
  int started;
  int width, height, channels;  /* source frames */
  int enc_w, enc_h;             /* encoded picture: padded to what the pixel format needs, or scaled */
  int pic_w, pic_h;             /* the picture after scaling (the source size when not scaled) */
  int scaled;
  struct SwsContext *fsws;      /* scaled: scene-linear float source -> float picture */
  float *planes;                /* scaled colour frames: the picture as G, B, R planes */
  float *slice;                 /* scaled colour frames: the rows being scaled as G, B, R planes */
  size_t slice_count;
  int next_row;                 /* the frame's next source row (frames may come in rows) */
  enum AVPixelFormat pix_fmt, src_fmt;
  AVFormatContext *fmt;
  AVCodecContext *enc;
  AVStream *st;
  struct SwsContext *sws;
  AVFrame *frame;
  AVPacket *pkt;
  float *work;                  /* the video's own copy of a frame (overlay, colour) */
  void *packed;                 /* quantised, padded, interleaved (sws input) */
  int64_t frames;
} video_sink;

/* FFmpeg's log callback is process-wide and has no getter, so a library cannot install one and put
 * the host's back: the sink leaves it alone, and only daybake_ffmpeg_log_capture (a program that
 * owns its process: the CLI) installs this one, which keeps the calling thread's last error line
 * for the failure message to quote and drops everything else. */
static _Thread_local char av_last_error[256];

static void av_log_quiet(void *avcl, int level, const char *fmt, va_list ap) {
  (void)avcl;
  if (level > AV_LOG_ERROR) return;
  vsnprintf(av_last_error, sizeof av_last_error, fmt, ap);
  av_last_error[strcspn(av_last_error, "\n")] = 0;
}

void daybake_ffmpeg_log_capture(int capture) {
  av_log_set_callback(capture ? av_log_quiet : av_log_default_callback);
}

/* av_strerror of `code`, plus the last error libav logged, if any. */
static const char *av_err(int code, char *buf, size_t size) {
  char e[96];
  av_strerror(code, e, sizeof e);
  if (av_last_error[0]) snprintf(buf, size, "%s (%s)", e, av_last_error);
  else snprintf(buf, size, "%s", e);
  av_last_error[0] = 0;
  return buf;
}

/* Colour tags for the stream: what a player needs to display the colour processor's output. */
static void color_tags(const char *cs, enum AVColorPrimaries *pri, enum AVColorTransferCharacteristic *trc) {
  *pri = AVCOL_PRI_UNSPECIFIED;
  *trc = AVCOL_TRC_UNSPECIFIED;
  /* BT.709 transfer is the tag players read as "BT.1886 display", which is what rec709_video
   * encodes for (inverse gamma 2.4; see presets/ocio/config.ocio). */
  if (!strcmp(cs, DAYBAKE_CS_VIDEO) || !strcmp(cs, "Rec.1886/Standard")) {
    *pri = AVCOL_PRI_BT709; *trc = AVCOL_TRC_BT709;
  } else if (!strcmp(cs, DAYBAKE_CS_SRGB) || !strcmp(cs, "sRGB/Standard")) {
    *pri = AVCOL_PRI_BT709; *trc = AVCOL_TRC_IEC61966_2_1;
  } else if (!strcmp(cs, DAYBAKE_CS_LINEAR)) {
    *pri = AVCOL_PRI_BT709; *trc = AVCOL_TRC_LINEAR;
  }
}

static void video_release(video_sink *v) {
  if (v->fmt) {
    if (v->fmt->pb) avio_closep(&v->fmt->pb);
    avformat_free_context(v->fmt);
    v->fmt = NULL;
  }
  avcodec_free_context(&v->enc);
  av_frame_free(&v->frame);
  av_packet_free(&v->pkt);
  sws_freeContext(v->sws);
  v->sws = NULL;
  sws_freeContext(v->fsws);
  v->fsws = NULL;
  free(v->planes);
  v->planes = NULL;
  free(v->slice);
  v->slice = NULL;
  v->slice_count = 0;
  free(v->work);
  free(v->packed);
  v->work = NULL;
  v->packed = NULL;
}

static void video_destroy(void *self) {
  video_sink *v = self;
  if (!v) return;
  video_release(v); /* the encoder is open from daybake_sink_video_open when the size was given */
  if (v->started) db_temp_discard(&v->part); /* neither finished nor aborted: drop the partial file */
  daybake_color_processor_free(v->proc);
  daybake_color_config_free(v->own_color);
  free(v->path);
  free(v);
}

/* Sends `frame` (NULL: flush) and writes every packet the encoder returns. */
static daybake_status video_encode(video_sink *v, AVFrame *frame, daybake_error *err) {
  char eb[400];
  int rc = avcodec_send_frame(v->enc, frame);
  if (rc < 0)
    return db_fail(err, DAYBAKE_E_IO, "video %s: encoder %s: %s", v->path, v->codec->name, av_err(rc, eb, sizeof eb));
  for (;;) {
    rc = avcodec_receive_packet(v->enc, v->pkt);
    if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return DAYBAKE_OK;
    if (rc < 0)
      return db_fail(err, DAYBAKE_E_IO, "video %s: encoder %s: %s", v->path, v->codec->name, av_err(rc, eb, sizeof eb));
    av_packet_rescale_ts(v->pkt, v->enc->time_base, v->st->time_base);
    v->pkt->stream_index = v->st->index;
    rc = av_interleaved_write_frame(v->fmt, v->pkt);
    if (rc < 0)
      return db_fail(err, DAYBAKE_E_IO, "video %s: writing a packet: %s", v->part.path, av_err(rc, eb, sizeof eb));
  }
}

/* Encoder, muxer and buffers for frames of this size; the temp file is created here. */
/* The sizes and the opened encoder for frames of width x height x channels: no file yet. */
static daybake_status video_open_encoder(video_sink *v, int width, int height, int channels, daybake_error *err) {
  char eb[400];
  int rc;
  daybake_frame dims = {.width = width, .height = height, .channels = channels};
  const daybake_frame *f = &dims;
  v->width = f->width;
  v->height = f->height;
  v->channels = f->channels;
  switch (v->kind) {
    case VC_H264:
    case VC_HEVC: v->pix_fmt = AV_PIX_FMT_YUV420P; v->src_fmt = AV_PIX_FMT_RGB24; break;
    case VC_PRORES: v->pix_fmt = AV_PIX_FMT_YUV422P10; v->src_fmt = AV_PIX_FMT_RGB48; break;
    /* Lossless means bit-exact: store the 16-bit quantised values as they are, grey as grey. */
    case VC_FFV1: v->pix_fmt = f->channels == 1 ? AV_PIX_FMT_GRAY16 : AV_PIX_FMT_GBRP16;
                  v->src_fmt = AV_PIX_FMT_NONE; break;
  }
  const AVPixFmtDescriptor *d = av_pix_fmt_desc_get(v->pix_fmt);
  int ax = 1 << d->log2_chroma_w, ay = 1 << d->log2_chroma_h;
  int longest = f->width > f->height ? f->width : f->height;
  v->scaled = v->max_size > 0 && longest > v->max_size;
  if (v->scaled) {
    /* Scaled to the longest side, the other in proportion, each rounded to what the chroma
     * subsampling needs (even for 4:2:0), so no padding is needed. */
    double k = (double)v->max_size / longest;
    v->enc_w = (int)(f->width * k / ax + 0.5) * ax;
    v->enc_h = (int)(f->height * k / ay + 0.5) * ay;
    if (v->enc_w > v->max_size) v->enc_w -= ax; /* an odd size: the even one below it */
    if (v->enc_h > v->max_size) v->enc_h -= ay;
    if (v->enc_w < ax) v->enc_w = ax;
    if (v->enc_h < ay) v->enc_h = ay;
    v->pic_w = v->enc_w;
    v->pic_h = v->enc_h;
  } else {
    v->enc_w = (f->width + ax - 1) / ax * ax;
    v->enc_h = (f->height + ay - 1) / ay * ay;
    v->pic_w = f->width;
    v->pic_h = f->height;
  }

  size_t n = (size_t)v->pic_w * (size_t)v->pic_h * (size_t)f->channels;
  v->work = db_alloc(n, sizeof(float), err);
  if (!v->work) return DAYBAKE_E_NOMEM;
  size_t bytes_per = v->src_fmt == AV_PIX_FMT_RGB24 ? 1 : 2;
  size_t packed_ch = v->kind == VC_FFV1 ? (size_t)f->channels : 3;
  v->packed = db_alloc((size_t)v->enc_w * (size_t)v->enc_h * packed_ch, bytes_per, err);
  if (!v->packed) return DAYBAKE_E_NOMEM;

  v->enc = avcodec_alloc_context3(v->codec);
  v->frame = av_frame_alloc();
  v->pkt = av_packet_alloc();
  if (!v->enc || !v->frame || !v->pkt) return db_fail(err, DAYBAKE_E_NOMEM, "video %s: out of memory", v->path);
  AVCodecContext *e = v->enc;
  e->width = v->enc_w;
  e->height = v->enc_h;
  e->pix_fmt = v->pix_fmt;
  e->framerate = v->frame_rate;
  e->time_base = av_inv_q(v->frame_rate);
  e->sample_aspect_ratio = (AVRational){1, 1};
  e->thread_count = VIDEO_ENCODER_THREADS;
  e->flags |= AV_CODEC_FLAG_BITEXACT;
  e->color_primaries = v->primaries;
  e->color_trc = v->transfer;
  if (v->pix_fmt == AV_PIX_FMT_GBRP16) {
    e->colorspace = AVCOL_SPC_RGB;
    e->color_range = AVCOL_RANGE_JPEG;
  } else if (v->pix_fmt == AV_PIX_FMT_GRAY16) {
    e->colorspace = AVCOL_SPC_BT709; /* grey: Y' = R' = G' = B' under any matrix */
    e->color_range = AVCOL_RANGE_JPEG;
  } else {
    e->colorspace = AVCOL_SPC_BT709;
    e->color_range = AVCOL_RANGE_MPEG;
  }
  if (v->ofmt->flags & AVFMT_GLOBALHEADER) e->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  switch (v->kind) {
    case VC_H264:
    case VC_HEVC:
      av_opt_set(e->priv_data, "preset", v->preset, 0);
      if (v->bitrate > 0) e->bit_rate = v->bitrate;
      else av_opt_set_double(e->priv_data, "crf",
                                v->crf >= 0 ? v->crf : v->kind == VC_HEVC ? VIDEO_DEFAULT_CRF_HEVC : VIDEO_DEFAULT_CRF, 0);
      if (v->kind == VC_HEVC) av_opt_set(e->priv_data, "x265-params", "log-level=none", 0);
      e->gop_size = (int)(2 * av_q2d(v->frame_rate) + 0.5); /* a keyframe every ~2 s for seeking */
      break;
    case VC_PRORES:
      av_opt_set(e->priv_data, "profile", "hq", 0);
      av_opt_set(e->priv_data, "vendor", "apl0", 0);
      break;
    case VC_FFV1:
      e->level = 3;
      e->gop_size = 1;
      e->slices = 4; /* fixed, like the thread count, so the bytes do not depend on the machine */
      av_opt_set_int(e->priv_data, "slicecrc", 1, 0);
      break;
  }
  if ((rc = avcodec_open2(e, v->codec, NULL)) < 0)
    return db_fail(err, DAYBAKE_E_UNSUPPORTED, "video %s: cannot open encoder %s for %dx%d %s: %s", v->path,
                   v->codec->name, v->enc_w, v->enc_h, av_get_pix_fmt_name(v->pix_fmt), av_err(rc, eb, sizeof eb));
  return DAYBAKE_OK;
}

static daybake_status video_start(video_sink *v, const daybake_frame *f, daybake_error *err) {
  char eb[400];
  int rc;
  daybake_status es = v->enc ? DAYBAKE_OK : video_open_encoder(v, f->width, f->height, f->channels, err);
  if (es != DAYBAKE_OK) return es;
  AVCodecContext *e = v->enc;

  /* the folder too is made here, not at open: opening a sink (validation) touches no disk */
  daybake_status ts = db_mkdir_parents(v->path, err);
  if (ts == DAYBAKE_OK) ts = db_temp_open(v->path, &v->part, err);
  if (ts != DAYBAKE_OK) return db_fail_prefix(err, ts, "video: ");
  v->started = 1; /* from here on the temp file exists and must be cleaned up */
  snprintf(v->part_url, sizeof v->part_url, "file:/proc/self/fd/%d", v->part.fd);
  if ((rc = avformat_alloc_output_context2(&v->fmt, v->ofmt, NULL, v->part_url)) < 0 || !v->fmt)
    return db_fail(err, DAYBAKE_E_NOMEM, "video %s: cannot create the muxer: %s", v->path, av_err(rc, eb, sizeof eb));
  v->fmt->flags |= AVFMT_FLAG_BITEXACT; /* no random UIDs or library versions: reproducible bytes */
  v->st = avformat_new_stream(v->fmt, NULL);
  if (!v->st) return db_fail(err, DAYBAKE_E_NOMEM, "video %s: out of memory", v->path);
  v->st->time_base = e->time_base;
  v->st->avg_frame_rate = v->frame_rate;
  if ((rc = avcodec_parameters_from_context(v->st->codecpar, e)) < 0)
    return db_fail(err, DAYBAKE_E_INTERNAL, "video %s: %s", v->path, av_err(rc, eb, sizeof eb));
  if (v->kind == VC_HEVC && !strcmp(v->ofmt->name, "mp4"))
    v->st->codecpar->codec_tag = MKTAG('h', 'v', 'c', '1'); /* the tag Apple players require */
  char comment[320], padded[64] = "";
  if (v->scaled)
    snprintf(padded, sizeof padded, " (scaled to %dx%d, area filter)", v->enc_w, v->enc_h);
  else if (v->enc_w != v->width || v->enc_h != v->height)
    snprintf(padded, sizeof padded, " (padded to %dx%d by edge replication)", v->enc_w, v->enc_h);
  snprintf(comment, sizeof comment, "daybake %s preview, colour space %s, source %dx%d%s", DAYBAKE_VERSION_STRING,
           v->colorspace, v->width, v->height, padded);
  av_dict_set(&v->fmt->metadata, "comment", comment, 0);
  if (!v->scaled && (v->enc_w != v->width || v->enc_h != v->height)) {
    char pad[64];
    snprintf(pad, sizeof pad, "right=%d bottom=%d", v->enc_w - v->width, v->enc_h - v->height);
    av_dict_set(&v->st->metadata, "daybake_padding", pad, 0); /* kept by Matroska only */
  }

  if ((rc = avio_open(&v->fmt->pb, v->part_url, AVIO_FLAG_WRITE)) < 0)
    return db_fail(err, DAYBAKE_E_IO, "video %s: cannot open %s through %s: %s", v->path, v->part.path, v->part_url,
                   av_err(rc, eb, sizeof eb));
  AVDictionary *mux_opts = NULL;
  if (!strcmp(v->ofmt->name, "mp4") || !strcmp(v->ofmt->name, "mov"))
    av_dict_set(&mux_opts, "movflags", "+faststart+write_colr", 0);
  rc = avformat_write_header(v->fmt, &mux_opts);
  av_dict_free(&mux_opts);
  if (rc < 0) return db_fail(err, DAYBAKE_E_IO, "video %s: writing the header: %s", v->path, av_err(rc, eb, sizeof eb));

  if (v->scaled) {
    /* The preview is scaled in scene-linear light, before the overlay and the colour conversion,
     * by area averaging: each picture pixel is the mean light of the map samples it covers (hard
     * shadow edges neither alias nor ring), and the colour conversion and the rest run on the
     * small picture only. */
    enum AVPixelFormat ff = f->channels == 1 ? AV_PIX_FMT_GRAYF32 : AV_PIX_FMT_GBRPF32;
    v->fsws = sws_getContext(f->width, f->height, ff, v->enc_w, v->enc_h, ff, SWS_AREA | SWS_ACCURATE_RND | SWS_BITEXACT,
                             NULL, NULL, NULL);
    if (!v->fsws)
      return db_fail(err, DAYBAKE_E_UNSUPPORTED, "video %s: swscale cannot scale %s %dx%d to %dx%d", v->path,
                     av_get_pix_fmt_name(ff), f->width, f->height, v->enc_w, v->enc_h);
    if (f->channels == 3) {
      size_t planes = 3 * (size_t)v->enc_w * (size_t)v->enc_h;
      if (!(v->planes = db_alloc(planes, sizeof(float), err))) return DAYBAKE_E_NOMEM;
    }
  }
  v->frame->format = v->pix_fmt;
  v->frame->width = v->enc_w;
  v->frame->height = v->enc_h;
  if ((rc = av_frame_get_buffer(v->frame, 0)) < 0)
    return db_fail(err, DAYBAKE_E_NOMEM, "video %s: frame buffer: %s", v->path, av_err(rc, eb, sizeof eb));

  if (v->src_fmt != AV_PIX_FMT_NONE) {
    /* Full-range RGB in, BT.709 matrix with TV (limited) range out, stated explicitly rather than
     * left to swscale's defaults (BT.601). Accurate rounding and full-chroma interpolation keep the
     * conversion as close to the float maths as 8/10 bits allow; BITEXACT makes it CPU-independent.
     */
    v->sws = sws_getContext(v->enc_w, v->enc_h, v->src_fmt, v->enc_w, v->enc_h, v->pix_fmt,
                            SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT | SWS_FULL_CHR_H_INP | SWS_BITEXACT,
                            NULL, NULL, NULL);
    if (!v->sws) return db_fail(err, DAYBAKE_E_UNSUPPORTED, "video %s: swscale cannot convert %s to %s", v->path,
                                av_get_pix_fmt_name(v->src_fmt), av_get_pix_fmt_name(v->pix_fmt));
    const int *coef = sws_getCoefficients(SWS_CS_ITU709);
    if (sws_setColorspaceDetails(v->sws, coef, 1, coef, 0, 0, 1 << 16, 1 << 16) < 0)
      return db_fail(err, DAYBAKE_E_UNSUPPORTED, "video %s: swscale rejects BT.709 coefficients", v->path);
  }
  return DAYBAKE_OK;
}

/* Scales source rows y0 .. y0 + rows - 1 into v->work (the picture), in float: swscale takes the
 * frame as slices in order, top to bottom, and writes each picture row once the source rows it
 * covers have come, so only the picture is held (a whole frame is one slice). */
static daybake_status video_scale_rows(video_sink *v, const float *src, int y0, int rows, daybake_error *err) {
  int w = v->width, pw = v->pic_w, ph = v->pic_h;
  if (v->channels == 1) {
    const uint8_t *sd[4] = {(const uint8_t *)src, NULL, NULL, NULL};
    int ss[4] = {w * 4, 0, 0, 0};
    uint8_t *dd[4] = {(uint8_t *)v->work, NULL, NULL, NULL};
    int ds[4] = {pw * 4, 0, 0, 0};
    sws_scale(v->fsws, sd, ss, y0, rows, dd, ds);
    return DAYBAKE_OK;
  }
  /* GBRP plane order: 0 = G, 1 = B, 2 = R. */
  static const int plane_of[3] = {2, 0, 1};
  size_t n = (size_t)w * (size_t)rows, pn = (size_t)pw * (size_t)ph;
  if (3 * n > v->slice_count) {
    float *g = db_alloc(3 * n, sizeof *g, err);
    if (!g) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "video %s: ", v->path);
    free(v->slice);
    v->slice = g;
    v->slice_count = 3 * n;
  }
  float *in = v->slice, *out = v->planes;
  for (size_t i = 0; i < n; i++)
    for (int c = 0; c < 3; c++) in[(size_t)plane_of[c] * n + i] = src[3 * i + (size_t)c];
  const uint8_t *sd[4] = {(const uint8_t *)in, (const uint8_t *)(in + n), (const uint8_t *)(in + 2 * n), NULL};
  int ss[4] = {w * 4, w * 4, w * 4, 0};
  uint8_t *dd[4] = {(uint8_t *)out, (uint8_t *)(out + pn), (uint8_t *)(out + 2 * pn), NULL};
  int ds[4] = {pw * 4, pw * 4, pw * 4, 0};
  sws_scale(v->fsws, sd, ss, y0, rows, dd, ds);
  if (y0 + rows == v->height)
    for (size_t i = 0; i < pn; i++)
      for (int c = 0; c < 3; c++) v->work[3 * i + (size_t)c] = out[(size_t)plane_of[c] * pn + i];
  return DAYBAKE_OK;
}

/* Quantises v->work into v->packed (interleaved, padded by repeating the last column and row).
 * A row at a time through the bulk quantisers, each picture value once: a grey picture's value
 * then fills the three channels, and padding copies what is packed already. */
#define VIDEO_PACK_CHUNK 256
static void video_pack(video_sink *v) {
  int w = v->pic_w, h = v->pic_h, ew = v->enc_w, eh = v->enc_h, ch = v->channels;
  int out_ch = v->kind == VC_FFV1 ? ch : 3;
  int u8 = v->src_fmt == AV_PIX_FMT_RGB24;
  size_t elem = u8 ? 1 : 2, px_bytes = (size_t)out_ch * elem, row_bytes = (size_t)ew * px_bytes;
  for (int y = 0; y < eh; y++) {
    unsigned char *dst = (unsigned char *)v->packed + (size_t)y * row_bytes;
    if (y >= h) {
      memcpy(dst, dst - row_bytes, row_bytes);
      continue;
    }
    const float *row = v->work + (size_t)y * (size_t)w * (size_t)ch;
    if (ch == out_ch) {
      if (u8) db_quantize_u8(row, (size_t)w * (size_t)ch, dst);
      else db_quantize_u16(row, (size_t)w * (size_t)ch, (uint16_t *)(void *)dst);
    } else { /* grey into RGB */
      for (int x0 = 0; x0 < w; x0 += VIDEO_PACK_CHUNK) {
        size_t n = (size_t)(w - x0 < VIDEO_PACK_CHUNK ? w - x0 : VIDEO_PACK_CHUNK);
        if (u8) {
          uint8_t q[VIDEO_PACK_CHUNK], *d = dst + (size_t)x0 * 3;
          db_quantize_u8(row + x0, n, q);
          for (size_t i = 0; i < n; i++) d[3 * i] = d[3 * i + 1] = d[3 * i + 2] = q[i];
        } else {
          uint16_t q[VIDEO_PACK_CHUNK], *d = (uint16_t *)(void *)dst + (size_t)x0 * 3;
          db_quantize_u16(row + x0, n, q);
          for (size_t i = 0; i < n; i++) d[3 * i] = d[3 * i + 1] = d[3 * i + 2] = q[i];
        }
      }
    }
    for (int x = w; x < ew; x++) memcpy(dst + (size_t)x * px_bytes, dst + (size_t)(w - 1) * px_bytes, px_bytes);
  }
}

static daybake_status video_emit(video_sink *v, const daybake_frame *f, daybake_error *err);

/* Rows y0 .. y0 + rows - 1 of a frame (f: its info and whole size; pixels: those rows), in order;
 * the frame is encoded when its last row has come. */
static daybake_status video_add_rows(void *self, const daybake_frame *f, int y0, int rows, const float *pixels,
                                     daybake_error *err) {
  video_sink *v = self;
  if (!f || !pixels || f->width <= 0 || f->height <= 0 || (f->channels != 1 && f->channels != 3))
    return db_fail(err, DAYBAKE_E_INVALID, "video %s: frame %d: needs pixels, a positive size and 1 or 3 channels",
                   v->path, f ? f->info.index : -1);
  if (rows < 1 || y0 < 0 || y0 + rows > f->height)
    return db_fail(err, DAYBAKE_E_INVALID, "video %s: frame %d: rows %d..%d of a %d-row frame", v->path, f->info.index, y0,
                   y0 + rows - 1, f->height);
  if (y0 == 0 && !v->started && (!v->enc || (f->width == v->width && f->height == v->height && f->channels == v->channels))) {
    daybake_status s = video_start(v, f, err);
    if (s != DAYBAKE_OK) return s;
  } else if (f->width != v->width || f->height != v->height || f->channels != v->channels) {
    return db_fail(err, DAYBAKE_E_INVALID, "video %s: frame %d is %dx%dx%d, earlier frames were %dx%dx%d", v->path,
                   f->info.index, f->width, f->height, f->channels, v->width, v->height, v->channels);
  }
  if (y0 != v->next_row)
    return db_fail(err, DAYBAKE_E_INVALID, "video %s: frame %d: rows from %d, where row %d is next", v->path, f->info.index,
                   y0, v->next_row);
  if (v->scaled) {
    daybake_status s = video_scale_rows(v, pixels, y0, rows, err);
    if (s != DAYBAKE_OK) return s;
  } else {
    size_t row = (size_t)f->width * (size_t)f->channels;
    memcpy(v->work + (size_t)y0 * row, pixels, (size_t)rows * row * sizeof(float));
  }
  v->next_row = y0 + rows == f->height ? 0 : y0 + rows;
  return v->next_row ? DAYBAKE_OK : video_emit(v, f, err);
}

static daybake_status video_add_frame(void *self, const daybake_frame *f, daybake_frame_record *record,
                                      daybake_error *err) {
  (void)record; /* one file for the whole sequence: no per-frame file or checksum */
  return video_add_rows(self, f, 0, f ? f->height : 0, f ? f->pixels : NULL, err);
}

/* The picture in v->work, complete: overlay, colour, packing and the encoder. */
static daybake_status video_emit(video_sink *v, const daybake_frame *f, daybake_error *err) {
  size_t count = (size_t)v->pic_w * (size_t)v->pic_h;
  if (v->overlay) db_overlay_draw(v->work, v->pic_w, v->pic_h, f->channels, &f->info);
  if (v->proc) {
    double t0 = db_sink_clock();
    daybake_status s = daybake_color_processor_apply(v->proc, v->work, count, f->channels, err);
    v->color_seconds += db_sink_clock() - t0;
    if (s != DAYBAKE_OK) { db_fail_prefix(err, s, "video %s: ", v->path); return s; }
  }
  video_pack(v);

  char eb[400];
  int rc = av_frame_make_writable(v->frame);
  if (rc < 0) return db_fail(err, DAYBAKE_E_NOMEM, "video %s: %s", v->path, av_err(rc, eb, sizeof eb));
  if (v->kind == VC_FFV1) {
    const uint16_t *src = v->packed;
    int ew = v->enc_w;
    if (v->channels == 1) {
      for (int y = 0; y < v->enc_h; y++)
        memcpy(v->frame->data[0] + (size_t)y * (size_t)v->frame->linesize[0], src + (size_t)y * (size_t)ew,
               (size_t)ew * 2);
    } else {
      /* GBRP plane order: 0 = G, 1 = B, 2 = R. */
      static const int plane_of[3] = {2, 0, 1};
      for (int y = 0; y < v->enc_h; y++)
        for (int c = 0; c < 3; c++) {
          uint16_t *dst = (uint16_t *)(v->frame->data[plane_of[c]] + (size_t)y * (size_t)v->frame->linesize[plane_of[c]]);
          const uint16_t *s = src + (size_t)y * (size_t)ew * 3 + (size_t)c;
          for (int x = 0; x < ew; x++) dst[x] = s[3 * x];
        }
    }
  } else {
    int bpp = v->src_fmt == AV_PIX_FMT_RGB24 ? 3 : 6;
    const uint8_t *src_data[4] = {v->packed, NULL, NULL, NULL};
    int src_stride[4] = {v->enc_w * bpp, 0, 0, 0};
    sws_scale(v->sws, src_data, src_stride, 0, v->enc_h, v->frame->data, v->frame->linesize);
  }
  v->frame->pts = v->frames;
  v->frame->color_primaries = v->enc->color_primaries;
  v->frame->color_trc = v->enc->color_trc;
  v->frame->colorspace = v->enc->colorspace;
  v->frame->color_range = v->enc->color_range;
  daybake_status s = video_encode(v, v->frame, err);
  if (s != DAYBAKE_OK) return s;
  v->frames++;
  return DAYBAKE_OK;
}

/* Flush, trailer, close, rename the temp file to the final name. */
static daybake_status video_close(video_sink *v, daybake_error *err) {
  char eb[400];
  daybake_status s = video_encode(v, NULL, err);
  if (s != DAYBAKE_OK) return s;
  int rc = av_write_trailer(v->fmt);
  if (rc < 0) return db_fail(err, DAYBAKE_E_IO, "video %s: writing the trailer: %s", v->path, av_err(rc, eb, sizeof eb));
  rc = avio_closep(&v->fmt->pb);
  if (rc < 0) return db_fail(err, DAYBAKE_E_IO, "video %s: closing: %s", v->part.path, av_err(rc, eb, sizeof eb));
  daybake_status cs = db_temp_commit(&v->part, v->path, err);
  if (cs != DAYBAKE_OK) return db_fail_prefix(err, cs, "video: ");
  video_release(v);
  v->started = 0;
  return DAYBAKE_OK;
}

static daybake_status video_finish(void *self, daybake_error *err) {
  video_sink *v = self;
  if (!v->started || v->frames == 0) {
    if (v->started) { video_release(v); db_temp_discard(&v->part); v->started = 0; }
    return db_fail(err, DAYBAKE_E_INVALID, "video %s: no frames were sent; nothing written", v->path);
  }
  daybake_status s = video_close(v, err);
  if (s != DAYBAKE_OK) { video_release(v); db_temp_discard(&v->part); v->started = 0; }
  return s;
}

static void video_abort(void *self) {
  video_sink *v = self;
  if (!v->started) return;
  /* With at least one frame the video is worth keeping: finalise it so it plays. */
  if (v->frames > 0) {
    daybake_error e;
    memset(&e, 0, sizeof e);
    if (video_close(v, &e) == DAYBAKE_OK) return;
    snprintf(v->abort_note, sizeof v->abort_note, "could not finalise the video with its %lld frames, so it was removed: %.400s",
             (long long)v->frames, e.message);
  }
  video_release(v);
  db_temp_discard(&v->part);
  v->started = 0;
}

static double video_color_seconds(void *self) { return ((video_sink *)self)->color_seconds; }
static const char *video_abort_note(void *self) { return ((video_sink *)self)->abort_note; }

static const daybake_sink_ops video_ops = {
  .name = "video", .add_frame = video_add_frame, .add_rows = video_add_rows, .finish = video_finish, .abort = video_abort,
  .destroy = video_destroy, .color_seconds = video_color_seconds, .abort_note = video_abort_note,
};

daybake_status daybake_sink_video_open(const daybake_video_options *opt, daybake_sink **out, daybake_error *err) {
  *out = NULL;
  if (!opt || !opt->path || !*opt->path) return db_fail(err, DAYBAKE_E_INVALID, "video: empty path");
  const char *path = opt->path;
  video_codec kind;
  const char *muxer;
  if (db_has_ext(path, ".mp4")) { kind = VC_H264; muxer = "mp4"; }
  else if (db_has_ext(path, ".mkv")) { kind = VC_FFV1; muxer = "matroska"; }
  else if (db_has_ext(path, ".mov")) { kind = VC_PRORES; muxer = "mov"; }
  else return db_fail(err, DAYBAKE_E_INVALID, "video '%s': unknown container (use .mp4, .mkv or .mov)", path);
  if (opt->codec && *opt->codec) {
    int found = 0;
    for (int i = 0; i < 4; i++)
      if (!strcmp(opt->codec, codec_table[i].name)) { kind = (video_codec)i; found = 1; }
    if (!found)
      return db_fail(err, DAYBAKE_E_INVALID, "output.video_codec: '%s' (use h264, hevc, ffv1 or prores)", opt->codec);
  }
  double fps = opt->fps == 0 ? 24.0 : opt->fps; /* 0: the documented default */
  if (!(fps > 0) || fps > 1000)
    return db_fail(err, DAYBAKE_E_INVALID, "output.fps: %g (must be in (0, 1000])", opt->fps);
  if (opt->crf > 51) return db_fail(err, DAYBAKE_E_INVALID, "output.crf: %d (0..51)", opt->crf);
  if (opt->bitrate < 0) return db_fail(err, DAYBAKE_E_INVALID, "output.bitrate: %lld (must be > 0)", (long long)opt->bitrate);
  const char *preset = opt->preset && *opt->preset ? opt->preset : "medium";
  static const char *presets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast", "medium",
                                  "slow", "slower", "veryslow", "placebo"};
  int preset_ok = 0;
  for (size_t i = 0; i < sizeof presets / sizeof presets[0]; i++) preset_ok |= !strcmp(preset, presets[i]);
  if (!preset_ok) return db_fail(err, DAYBAKE_E_INVALID, "output.video_preset: '%s' is not an x264/x265 preset", preset);

  const AVCodec *codec = avcodec_find_encoder_by_name(codec_table[kind].encoder);
  if (!codec)
    return db_fail(err, DAYBAKE_E_UNSUPPORTED, "video %s: codec %s needs the %s encoder, which this FFmpeg build lacks",
                   path, codec_table[kind].name, codec_table[kind].encoder);
  const AVOutputFormat *ofmt = av_guess_format(muxer, NULL, NULL);
  if (!ofmt) return db_fail(err, DAYBAKE_E_UNSUPPORTED, "video %s: FFmpeg lacks the %s muxer", path, muxer);
  if (avformat_query_codec(ofmt, codec->id, FF_COMPLIANCE_NORMAL) != 1)
    return db_fail(err, DAYBAKE_E_INVALID, "video %s: codec %s cannot be stored in a %s file", path,
                   codec_table[kind].name, muxer);

  video_sink *v = db_calloc(1, sizeof *v, err);
  if (!v) return DAYBAKE_E_NOMEM;
  v->kind = kind;
  v->codec = codec;
  v->ofmt = ofmt;
  v->frame_rate = av_d2q(fps, 1001000);
  v->crf = opt->crf;
  v->bitrate = opt->bitrate;
  snprintf(v->preset, sizeof v->preset, "%s", preset);
  v->overlay = opt->overlay;
  if (opt->max_size < 0) { video_destroy(v); return db_fail(err, DAYBAKE_E_INVALID, "output.video_size: %d (0 = full size, or pixels)", opt->max_size); }
  v->max_size = opt->max_size;
  v->path = strdup(path);
  v->part.fd = -1;
  if (!v->path) { video_destroy(v); return db_fail(err, DAYBAKE_E_NOMEM, "video %s: out of memory", path); }

  const char *cs = opt->colorspace && *opt->colorspace ? opt->colorspace : DAYBAKE_CS_VIDEO;
  snprintf(v->colorspace, sizeof v->colorspace, "%s", cs);
  color_tags(cs, &v->primaries, &v->transfer);
  const daybake_color_config *cfg = opt->color;
  daybake_status s;
  if (!cfg) { /* a preview is for eyes: without a config, use $OCIO or the shipped one */
    if ((s = daybake_color_config_open(NULL, &v->own_color, err)) != DAYBAKE_OK) {
      video_destroy(v);
      db_fail_prefix(err, s, "video %s: ", path);
      return s;
    }
    cfg = v->own_color;
  }
  if ((s = daybake_color_processor_create(cfg, DAYBAKE_CS_LINEAR, cs, &v->proc, err)) != DAYBAKE_OK) {
    video_destroy(v);
    db_fail_prefix(err, s, "video %s: ", path);
    return s;
  }
  if (daybake_color_processor_is_noop(v->proc)) { daybake_color_processor_free(v->proc); v->proc = NULL; }
  if (opt->width > 0 && opt->height > 0 && (opt->channels == 1 || opt->channels == 3) &&
      (s = video_open_encoder(v, opt->width, opt->height, opt->channels, err)) != DAYBAKE_OK) {
    video_destroy(v);
    return s;
  }

  *out = daybake_sink_new(&video_ops, v, err);
  if (!*out) { video_destroy(v); return DAYBAKE_E_NOMEM; }
  return DAYBAKE_OK;
}
