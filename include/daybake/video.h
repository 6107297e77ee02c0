/* Preview video through FFmpeg's libavcodec/libavformat/libswscale, as a frame sink. */
#ifndef DAYBAKE_VIDEO_H
#define DAYBAKE_VIDEO_H

#include "daybake/encode.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct daybake_video_options {
  const char *path;          /* .mp4 (H.264, yuv420p), .mkv (FFV1, lossless), .mov (ProRes 422 HQ);
                                codec overrides the choice by extension */
  const char *codec;         /* NULL/"" auto, or "h264", "hevc", "ffv1", "prores" */
  double fps;                /* > 0, default 24 */
  int crf;                   /* < 0: default (H.264 12, HEVC 10: measured for >= 40 dB PSNR);
                                0..51 otherwise (0 = lossless x264, large files) */
  int64_t bitrate;           /* > 0: target bit rate in bit/s instead of crf */
  const char *preset;        /* x264/x265 preset ("medium" default) */
  const daybake_color_config *color; /* NULL: the sink opens $OCIO or the shipped config */
  const char *colorspace;    /* NULL: rec709_video; a space of `color` or "DISPLAY/VIEW". Sets the
                                transfer tag: rec709_video bt709, srgb_texture iec61966-2-1,
                                lin_rec709 linear, others unspecified */
  int overlay;               /* 1: burn in local time and sun elevation (the video's own copy only) */
  int max_size;              /* > 0: frames whose longer side exceeds it are scaled down (area filter)
                                to that longest side, the other in proportion, rounded to what the
                                pixel format needs; 0: encoded at the frame size */
  int width, height, channels; /* > 0: the frames' size, known in advance: the encoder is opened
                                  (and refuses a size it cannot encode) here, before any file or
                                  frame exists; 0: at the first frame */
} daybake_video_options;

/* Checks the options, the encoder and the colour processor; creates no file or folder. The file is
 * written to a fresh temp file beside PATH (O_EXCL|O_NOFOLLOW) from the first frame, which also
 * makes PATH's folder, and renamed to PATH by finish, or by abort when at least one frame
 * was encoded (abort with none leaves nothing). Frame sizes the pixel format cannot take (odd for
 * 4:2:0/4:2:2) are padded by repeating the edge and the container's comment records the source size. */
daybake_status daybake_sink_video_open(const daybake_video_options *opt, daybake_sink **out,
                                       daybake_error *err);

/* FFmpeg logs through one process-wide callback (av_log_set_callback) that cannot be read back, so
 * the video sink never sets it: messages of its encoder and muxer (x264's [info] lines, the mp4
 * muxer's second pass) reach whatever callback the host has, by default FFmpeg's own (stderr, at
 * av_log_get_level()). A program that owns its process may call this once, before any video sink
 * exists, to hand the callback to daybake: 1 drops FFmpeg's messages and quotes the last error line
 * of the failing thread in daybake_error's message (what the daybake CLI does); 0 puts FFmpeg's
 * default callback back. This is the one daybake call that changes process-wide state; a host
 * with its own av_log callback does not call it. */
void daybake_ffmpeg_log_capture(int capture);

#ifdef __cplusplus
}
#endif
#endif
