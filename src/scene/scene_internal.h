/* The scene's fields (daybake_scene is opaque in the public API): one per preset key, read by the
 * library's stages; scene.c's key table maps each key to its field. */
#ifndef DAYBAKE_SCENE_SCENE_INTERNAL_H
#define DAYBAKE_SCENE_SCENE_INTERNAL_H

#include <stdint.h>
#include "daybake/scene.h"

struct daybake_scene {
  char name[128];                     /* preset file stem, "default" for the built-in scene */
  char base_dir[DAYBAKE_PATH_MAX];    /* folder relative paths in the preset resolve against */

  struct {
    char heightmap[DAYBAKE_PATH_MAX]; /* "" = generated terrain */
    int size;                         /* generated terrain: samples per side */
    uint64_t seed;
    double cell_size, cell_size_y;    /* metres; cell_size_y 0 = same as cell_size */
    double height_scale, height_offset;
    daybake_edge edge;
    int has_nodata;
    double nodata;
    int nodata_hole;                  /* 1: holes (no shadow, bake as 0); 0: fill (default) */
    double north_offset;              /* degrees: true azimuth of grid-up (subtracted from the sun
                                         azimuth); NAN = auto (the file's grid convergence, else 0) */
    int band;                         /* band (channel) of the heightmap file, 1-based */
    daybake_normal_alg normals;
    int tile;                         /* rows per tile of a tiled bake (daybake plan); 0 = whole */
    double memory_budget;             /* MiB a bake's window and frame buffers may take; 0 = none */
  } terrain;

  struct {
    daybake_sun_mode mode;
    double latitude, longitude, site_elevation;
    char timezone[64];
    char date[32];
    char start[32], end[32];
    double step;                      /* minutes; 0 when frames is used */
    int frames;
    double pressure, temperature;
    double delta_t;                   /* NaN = model */
    daybake_switch refraction;        /* auto: on for astronomical, off for keyframes */
    char keyframes[2048];
  } sun;

  struct {
    daybake_method method;
    double ambient;
    double sun_color[3], shadow_color[3];
    daybake_switch soft;
    daybake_switch curvature;
    double refraction_coefficient;    /* k of R_eff = R / (1 - k) */
    daybake_switch atmosphere;        /* sun colour and intensity from air mass */
    double turbidity;
    daybake_sky_mode sky;
    double horizon_tolerance;         /* degrees */
    double march_step;                /* cells */
  } light;

  struct {
    char dir[DAYBAKE_PATH_MAX];
    char images[DAYBAKE_PATH_MAX];    /* pattern relative to dir; "" = no image sequence */
    int image_bits;                   /* 0 = format default */
    char image_colorspace[64];
    char video[DAYBAKE_PATH_MAX];     /* relative to dir; "" = none */
    int video_size;                   /* longest side of the video in pixels; 0 = map size */
    char video_codec[16];
    double fps;
    int crf;                          /* -1 = encoder default */
    int64_t bitrate;                  /* 0 = use crf */
    char video_preset[32];
    char video_colorspace[64];
    int overlay;
    char texture_array[DAYBAKE_PATH_MAX]; /* comma-separated: *.ktx2, *.exr (stack), *.atlas.png */
    char texture_format[16];          /* auto, r8, rgba8_srgb, r16f, rgba16f */
    int mipmaps;
    char texture_colorspace[64];
    char ocio_config[DAYBAKE_PATH_MAX];
    char sun_hours[DAYBAKE_PATH_MAX];   /* GeoTIFF of hours of direct sun, relative to dir; "" none */
    char irradiation[DAYBAKE_PATH_MAX]; /* GeoTIFF of clear-sky direct irradiation, Wh/m^2; "" none */
  } output;

  /* Which keys a preset or --set gave (bit i = key i of daybake_scene_keys), so that values a
   * heightmap file declares are used unless the user set them. The built-in default scene's own
   * values count as not given. */
  uint64_t given[2];
};

#endif
