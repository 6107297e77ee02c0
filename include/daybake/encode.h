/* Frame sinks and the manifest. The tracer produces a stream of frames; each sink accepts them
 * one at a time and is finished explicitly (libavcodec-style send/finish), so adding a sink never
 * touches the tracer. Sinks receive scene-linear floats and convert to their own colour space.
 *
 * Checksums (manifest, `daybake verify`): XXH3-128 of a frame's decoded pixel data in the type the
 * file stores (uint8, uint16 little-endian, half or float), row-major, channels interleaved, so
 * container metadata and compression do not change them. */
#ifndef DAYBAKE_ENCODE_H
#define DAYBAKE_ENCODE_H

#include <stddef.h>
#include <stdint.h>
#include "daybake/color.h"
#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct daybake_frame_info {
  int index;                 /* frame index within the whole day (not within a --frames range) */
  double utc;                /* UTC seconds */
  char utc_text[32];         /* "2026-06-21T04:12:00Z" */
  char local_text[40];       /* "2026-06-21T06:12:00+02:00" */
  double azimuth_deg;        /* sun azimuth, clockwise from true north */
  double elevation_deg;      /* sun elevation as used for the bake */
} daybake_frame_info;

typedef struct daybake_frame {
  daybake_frame_info info;
  int width, height;
  int channels;              /* 1 (grey) or 3 (RGB) */
  const float *pixels;       /* scene-linear Rec.709, row-major, interleaved, in [0, 1] */
} daybake_frame;

/* What a sink reports about one frame, for the manifest. */
typedef struct daybake_frame_record {
  char file[512];            /* path relative to the output folder; "" if the sink writes none */
  char checksum[33];         /* XXH3-128 as 32 lowercase hex digits; "" if none */
  /* What the checksum covers (set by the sinks that fill checksum; the manifest records it so
   * `daybake verify` can say what it hashed): */
  char pixel_type[8];        /* "uint8", "uint16", "half" or "float" */
  int width, height, channels;
} daybake_frame_record;

typedef struct daybake_sink daybake_sink;

/* Sends one frame. On failure the sink is left to daybake_sink_abort. */
daybake_status daybake_sink_add_frame(daybake_sink *sink, const daybake_frame *frame,
                                      daybake_frame_record *record, daybake_error *err);
/* Sends rows y0 .. y0 + rows - 1 of a frame (pixels: those rows; frame: the info and whole size),
 * in order; only for a sink that takes rows (daybake_sink_takes_rows). */
daybake_status daybake_sink_add_rows(daybake_sink *sink, const daybake_frame *frame, int y0, int rows,
                                     const float *pixels, daybake_error *err);
/* 1 when the sink takes frames in rows (it never needs a whole frame from its caller). */
int daybake_sink_takes_rows(const daybake_sink *sink);
/* Completes the output (trailers, indexes). */
daybake_status daybake_sink_finish(daybake_sink *sink, daybake_error *err);
/* After a failure or interrupt: keeps what is complete and valid (finalising a video with the
 * frames it has), removes what would be corrupt or empty. */
void daybake_sink_abort(daybake_sink *sink);
void daybake_sink_free(daybake_sink *sink);
const char *daybake_sink_name(const daybake_sink *sink);
/* The ops' concurrent flag: 1 when frames may be sent from several threads at once. */
int daybake_sink_concurrent(const daybake_sink *sink);
/* Seconds the sink has spent converting colour (0 when it does not say). */
double daybake_sink_color_seconds(const daybake_sink *sink);
/* What the last abort could not keep, or "". */
const char *daybake_sink_abort_note(const daybake_sink *sink);

/* Generic constructor for sink implementations (src/encode/sink.c). */
typedef struct daybake_sink_ops {
  const char *name;
  daybake_status (*add_frame)(void *self, const daybake_frame *frame, daybake_frame_record *record,
                              daybake_error *err);
  daybake_status (*finish)(void *self, daybake_error *err);
  void (*abort)(void *self);
  void (*destroy)(void *self);
  /* 1: add_frame may run for different frames on several threads at once, in any order (each
   * call uses only its own buffers), as a bake does for per-frame files; 0: one frame at a time,
   * in order. */
  int concurrent;
  /* Optional: seconds spent in colour conversion so far (the bake's per-stage timings). */
  double (*color_seconds)(void *self);
  /* Optional: after abort, what it could not keep ("" when all went well), e.g. a video that could
   * not be finalised on a full disk; the bake adds it to its failure message. */
  const char *(*abort_note)(void *self);
  /* Optional: a frame in rows, top to bottom, for a caller that holds a strip, not a frame (a
   * merge): frame gives the frame's info and whole size (its pixels unused), pixels the `rows`
   * rows from row y0; the frame is complete when its last row has come. The bytes are those of
   * add_frame with the whole frame. */
  daybake_status (*add_rows)(void *self, const daybake_frame *frame, int y0, int rows, const float *pixels,
                             daybake_error *err);
} daybake_sink_ops;
daybake_sink *daybake_sink_new(const daybake_sink_ops *ops, void *self, daybake_error *err);

/* Georeferencing an output raster carries (GeoTIFF: CRS, geotransform, NoData), the input
 * heightmap's, so outputs overlay it in GIS tools. */
typedef struct daybake_raster_geo {
  const char *crs_wkt;       /* NULL: no CRS */
  int has_transform;
  double transform[6];       /* GDAL geotransform of the grid (pixel-is-area) */
  int has_nodata;
  double nodata;
} daybake_raster_geo;

/* ---- Image sequence (OpenImageIO; TIFF through GDAL) ---- */

/* One image written on its own (what `daybake shade` writes), outside any sink. */
typedef struct daybake_image_attr {
  const char *name;     /* e.g. "daybake:layer" */
  const char *text;     /* a text attribute, or NULL for the number */
  double number;        /* a float attribute when text is NULL */
} daybake_image_attr;

typedef struct daybake_image_write_options {
  int bits;             /* PNG/TIFF 8 or 16 (unsigned, values in [0, 1] rounded); EXR 16 (half)
                           or 32 (float, zip-compressed); 0 = 16 for PNG/TIFF, 32 for EXR */
  const daybake_image_attr *attrs;
  int nattrs;
  const daybake_raster_geo *geo; /* NULL, or georeferencing (TIFF only) */
  int make_folders;     /* 1: create the missing folders of path; 0: a missing folder is an error */
} daybake_image_write_options;

/* Writes width x height x channels (1, 3 or 4, interleaved) float samples to `path` as data (no
 * colour transform), the format from its extension (.png, .tif/.tiff, .exr): written to a temp
 * file beside it and renamed, so `path` is the whole new image or untouched. opt NULL = defaults. */
daybake_status daybake_image_write(const char *path, const float *pixels, int width, int height, int channels,
                                   const daybake_image_write_options *opt, daybake_error *err);

/* Writes `size` bytes to `path` the same way (temp file beside it, renamed): a report or a table. */
daybake_status daybake_file_write(const char *path, const void *data, size_t size, daybake_error *err);

typedef struct daybake_image_options {
  const char *dir;           /* output folder; the pattern is relative to it */
  const char *pattern;       /* printf pattern with one %d for the frame index, e.g.
                                "frames/frame_%04d.exr"; the extension picks the format
                                (.exr, .png, .tif/.tiff) */
  int bits;                  /* EXR: 16 (half, default) or 32 (float); PNG/TIFF: 8 (default) or 16 */
  const daybake_color_config *color; /* NULL: no conversion */
  const char *colorspace;    /* NULL: lin_rec709 for EXR, srgb_texture for PNG/TIFF */
  const daybake_raster_geo *geo; /* NULL or the georeferencing TIFF frames carry (GeoTIFF) */
} daybake_image_options;

/* Every sink's open checks its options and touches no disk; folders are made with the first
 * frame, and files are written to fresh temp files beside their names and renamed. */
daybake_status daybake_sink_images_open(const daybake_image_options *opt, daybake_sink **out,
                                        daybake_error *err);

/* ---- KTX2 texture array (our own writer: no Debian package writes KTX2) ---- */

typedef enum daybake_ktx2_format {
  DAYBAKE_KTX2_AUTO = 0,     /* R8_UNORM for grey, R8G8B8A8_SRGB for colour */
  DAYBAKE_KTX2_R8_UNORM,
  DAYBAKE_KTX2_R8G8B8A8_SRGB,
  DAYBAKE_KTX2_R16_SFLOAT,
  DAYBAKE_KTX2_R16G16B16A16_SFLOAT
} daybake_ktx2_format;

typedef struct daybake_ktx2_options {
  const char *path;          /* the .ktx2 file (absolute, or relative to the process cwd) */
  daybake_ktx2_format format;
  int mipmaps;               /* 1: full mip chain */
  int layers;                /* number of frames that will be sent (array layers) */
  const daybake_color_config *color;
  const char *colorspace;    /* NULL: srgb_texture for R8G8B8A8_SRGB, lin_rec709 for R8_UNORM and
                                the half formats (the DFD's transfer function, sRGB only for _SRGB
                                formats, must describe what is stored) */
} daybake_ktx2_options;

daybake_status daybake_sink_ktx2_open(const daybake_ktx2_options *opt, daybake_sink **out,
                                      daybake_error *err);

/* ---- Multi-subimage EXR (one subimage per frame) and flipbook atlas PNG ---- */

typedef struct daybake_stack_options {
  const char *path;          /* FILE.exr (multi-subimage) or FILE.atlas.png (grid of frames) */
  int frames;                /* number of frames that will be sent (atlas grid size) */
  const daybake_color_config *color;
  const char *colorspace;
} daybake_stack_options;

daybake_status daybake_sink_exr_layers_open(const daybake_stack_options *opt, daybake_sink **out,
                                            daybake_error *err);
/* The atlas grid (columns x rows) is chosen near-square; read it back for the manifest. */
daybake_status daybake_sink_atlas_open(const daybake_stack_options *opt, daybake_sink **out,
                                       int *columns, int *rows, daybake_error *err);

/* ---- Checksums and the manifest ---- */

/* XXH3-128 of bytes as 32 lowercase hex digits + NUL. */
void daybake_checksum(const void *data, size_t size, char hex[33]);

/* Decodes an image file (OpenImageIO) in its stored type and checksums its pixels. Only a regular
 * file is opened (never blocking on a FIFO or device), and only images of at most
 * DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT samples per subimage (an EXR: of at most 4 channels per part;
 * a TIFF: of at most 64 pages) are decoded. */
daybake_status daybake_checksum_image_file(const char *path, char hex[33], daybake_error *err);

typedef struct daybake_manifest daybake_manifest;

/* Starts a manifest at `path`. `scene_json` is a complete JSON object describing the scene (it is
 * embedded as is under "scene"); `extra_json` NULL or an object whose members are merged at the top
 * level (e.g. "models", "atlas"). The file is first written with the first frame (so a file already
 * at `path` stays until then) and rewritten atomically as frames are added (after every frame while
 * a rewrite is cheap, paced to ~1/8 of the time otherwise) and at close, so a bake that fails
 * halfway leaves a valid manifest of the frames already written ("complete": false); after a
 * crash, the last few frames may be on disk but not yet listed. */
daybake_status daybake_manifest_open(const char *path, const char *scene_json,
                                     daybake_manifest **out, daybake_error *err);
/* Adds a top-level member (value is raw JSON) written with the next rewrite. */
daybake_status daybake_manifest_set(daybake_manifest *m, const char *key, const char *json_value,
                                    daybake_error *err);
daybake_status daybake_manifest_add_frame(daybake_manifest *m, const daybake_frame_info *info,
                                          const daybake_frame_record *record, daybake_error *err);
/* Frees m without writing (a bake that wrote no frame). */
void daybake_manifest_discard(daybake_manifest *m);
/* Final rewrite with "complete": complete. Frees m. */
daybake_status daybake_manifest_close(daybake_manifest *m, int complete, daybake_error *err);

/* What verify found, behind accessors (opaque: its lists may grow without changing the ABI).
 * daybake_verify_report_create makes an empty one; daybake_verify fills it. */
typedef struct daybake_verify_report daybake_verify_report;
daybake_verify_report *daybake_verify_report_create(void); /* NULL when out of memory */
void daybake_verify_report_free(daybake_verify_report *report);
int daybake_verify_report_frames(const daybake_verify_report *report);     /* frames listed */
int daybake_verify_report_checked(const daybake_verify_report *report);    /* frames with a file and a checksum
                                                                              (the others are not decoded) */
int daybake_verify_report_mismatched(const daybake_verify_report *report); /* decode to another checksum */
int daybake_verify_report_missing(const daybake_verify_report *report);    /* missing or unreadable */
int daybake_verify_report_complete(const daybake_verify_report *report);   /* the manifest's "complete" */
/* Comma-separated "index:file" of the mismatched and missing frames. */
const char *daybake_verify_report_bad(const daybake_verify_report *report);
/* The same frames one per line, "INDEX FILE: checksum differs" or "INDEX FILE: missing or
 * unreadable (REASON)", for people; cut with a last line "..." when long. */
const char *daybake_verify_report_details(const daybake_verify_report *report);

typedef struct daybake_verify_options {
  int allow_outside;           /* 1: frame files may be absolute, contain "..", be symlinks or lie
                                  outside the manifest's folder; 0 (default): such entries are
                                  reported unreadable and never opened */
  long long max_image_samples; /* per decoded subimage; 0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT */
  long long max_manifest_bytes;/* 0 = 256 MiB */
} daybake_verify_options;

/* Recomputes every frame's checksum. Returns OK when all match, DAYBAKE_E_MISMATCH when some
 * differ or are missing (report says which), another status when the manifest is unreadable.
 * Only regular files are read (a FIFO or device is refused, not waited on). report->complete
 * says whether the manifest says the bake finished. opt NULL = defaults. */
daybake_status daybake_verify_with(const char *manifest_path, const daybake_verify_options *opt,
                                   daybake_verify_report *report, daybake_error *err);
/* daybake_verify_with(manifest_path, NULL, report, err). */
daybake_status daybake_verify(const char *manifest_path, daybake_verify_report *report,
                              daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
