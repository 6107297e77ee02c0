/* C interface to a small raster canvas drawn with OpenImageIO's ImageBufAlgo (oiio_draw.cpp):
 * lines, boxes, anti-aliased discs and FreeType text, written as an 8-bit RGB image. Used for
 * the PNG form of the `daybake bench` plot. Every error names the file or the font. */
#ifndef DAYBAKE_ENCODE_OIIO_DRAW_H
#define DAYBAKE_ENCODE_OIIO_DRAW_H

#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The font text is drawn with, looked up by OpenImageIO in its font search path (the folders in
 * $OPENIMAGEIO_FONTS, then /usr/share/fonts and its subfolders, ...); Debian's fonts-dejavu-core
 * installs it. */
#define DB_CANVAS_FONT "DejaVuSans"

typedef struct db_canvas db_canvas;

/* Colours are linear 0..1 floats, stored as given (no transfer function): the plot's sRGB hex
 * colours pass straight through to the 8-bit file. */
typedef struct db_rgb { float r, g, b; } db_rgb;

typedef enum db_text_align { DB_TEXT_LEFT = 0, DB_TEXT_CENTER, DB_TEXT_RIGHT } db_text_align;

/* A width x height canvas filled with `background`; NULL with err filled on failure. */
db_canvas *db_canvas_create(int width, int height, db_rgb background, daybake_error *err);
void db_canvas_free(db_canvas *c);

/* One-pixel line between pixel centres, both ends included. */
void db_canvas_line(db_canvas *c, int x0, int y0, int x1, int y1, db_rgb colour);
/* Box with corners (x0, y0) and (x1, y1), both included: outline, or filled when fill != 0. */
void db_canvas_box(db_canvas *c, int x0, int y0, int x1, int y1, db_rgb colour, int fill);
/* `colour` over pixel (x, y) with opacity `coverage` in [0, 1]; outside the canvas: nothing. */
void db_canvas_point(db_canvas *c, int x, int y, db_rgb colour, float coverage);
/* Filled disc of `radius` pixels centred at (cx, cy) (pixel centres sit at integers), its edge
 * anti-aliased by 4x4 samples per pixel. */
void db_canvas_disc(db_canvas *c, double cx, double cy, double radius, db_rgb colour);

/* UTF-8 `text`, `size` pixels high, its baseline through (x, y) and aligned there by `align`.
 * vertical != 0 turns it 90 degrees counter-clockwise (it reads upwards and its glyphs stand left
 * of x). Text past the canvas edge is clipped. Fails when the font cannot be found. */
daybake_status db_canvas_text(db_canvas *c, int x, int y, const char *text, int size, db_rgb colour,
                              db_text_align align, int vertical, daybake_error *err);

/* Writes the canvas as 8-bit RGB in the format of `path`'s extension (PNG for the plot), through
 * "path.tmp" renamed into place: a failure leaves no file and any old one untouched. */
daybake_status db_canvas_write(const db_canvas *c, const char *path, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
