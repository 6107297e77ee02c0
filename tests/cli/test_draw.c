/* Drawing canvas (oiio_draw.h): known lines, boxes, discs and text land where asked and nowhere
 * else in the PNG read back, two writes give the same bytes, and failed writes leave no file. */
#include <errno.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/oiio_draw.h"
#include "encode/oiio_image.h"
#include "test.h"

#define W 160
#define H 100

typedef struct readback { int w, h, c, subimages; db_pixel_type type; unsigned char px[W * H * 3]; } readback;

static int keep(void *ctx, int sub, const db_image *im) {
  readback *r = ctx;
  r->subimages++;
  r->w = im->width; r->h = im->height; r->c = im->channels; r->type = im->type;
  if (im->type == DB_PIXEL_U8 && im->width == W && im->height == H && im->channels == 3)
    memcpy(r->px, im->pixels, sizeof r->px);
  return 0;
}

static const unsigned char *at(const readback *r, int x, int y) { return r->px + ((size_t)y * W + x) * 3; }
static int is_rgb(const readback *r, int x, int y, int R, int G, int B) {
  const unsigned char *p = at(r, x, y);
  return p[0] == R && p[1] == G && p[2] == B;
}
static int is_white(const readback *r, int x, int y) { return is_rgb(r, x, y, 255, 255, 255); }
/* Text is black, anti-aliased: any pixel clearly darker than the background is ink. */
static int is_ink(const readback *r, int x, int y) {
  const unsigned char *p = at(r, x, y);
  return p[0] < 200 && p[0] == p[1] && p[1] == p[2];
}

typedef struct inkbox { int n, x0, x1, y0, y1; double sx; } inkbox;
static inkbox ink_in(const readback *r, int x0, int y0, int x1, int y1) {
  inkbox b = {0, W, -1, H, -1, 0};
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++)
      if (is_ink(r, x, y)) {
        b.n++; b.sx += x;
        if (x < b.x0) b.x0 = x;
        if (x > b.x1) b.x1 = x;
        if (y < b.y0) b.y0 = y;
        if (y > b.y1) b.y1 = y;
      }
  return b;
}

static int exists(const char *path) { struct stat st; return stat(path, &st) == 0; }

static const db_rgb white = {1, 1, 1}, black = {0, 0, 0}, red = {1, 0, 0}, blue = {0, 0, 1}, green = {0, 1, 0};

static void draw(db_canvas *c, daybake_error *err) {
  db_canvas_line(c, 5, 4, 150, 4, red);
  db_canvas_box(c, 5, 60, 40, 90, blue, 0);
  db_canvas_box(c, 50, 60, 60, 70, green, 1);
  db_canvas_point(c, 70, 80, black, 0.5f);
  db_canvas_point(c, -3, 500, black, 1.0f); /* off the canvas: ignored */
  db_canvas_disc(c, 90.0, 80.0, 5.0, blue);
  CHECK_OK(db_canvas_text(c, 10, 30, "Ag 10", 14, black, DB_TEXT_LEFT, 0, err), err);
  CHECK_OK(db_canvas_text(c, 100, 30, "mid", 12, black, DB_TEXT_CENTER, 0, err), err);
  CHECK_OK(db_canvas_text(c, 150, 50, "end", 12, black, DB_TEXT_RIGHT, 0, err), err);
  CHECK_OK(db_canvas_text(c, 130, 95, "up", 12, black, DB_TEXT_LEFT, 1, err), err);
  CHECK_OK(db_canvas_text(c, 10, 10, "", 12, black, DB_TEXT_LEFT, 0, err), err); /* nothing */
}

int main(void) {
  const char *dir = test_tmpdir("encode_draw");
  daybake_error err = {0};
  char a[2200], b[2200];
  snprintf(a, sizeof a, "%s/a.png", dir);
  snprintf(b, sizeof b, "%s/b.png", dir);

  db_canvas *c = db_canvas_create(W, H, white, &err);
  CHECK_MSG(c != NULL, "%s", err.message);
  if (!c) return test_done();
  draw(c, &err);
  CHECK_OK(db_canvas_write(c, a, &err), &err);
  db_canvas_free(c);
  /* Determinism: a second canvas drawn the same way gives the same file, byte for byte. */
  c = db_canvas_create(W, H, white, &err);
  if (!c) return test_done();
  draw(c, &err);
  CHECK_OK(db_canvas_write(c, b, &err), &err);

  char cmd[4600];
  snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", a, b);
  CHECK(system(cmd) == 0);
  FILE *f = fopen(a, "rb");
  unsigned char sig[8] = {0};
  CHECK(f && fread(sig, 1, 8, f) == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0);
  if (f) fclose(f);
  CHECK(test_temps_left(a) == 0);

  readback r = {0};
  CHECK_OK(db_image_read(a, keep, &r, &err), &err);
  CHECK(r.subimages == 1 && r.w == W && r.h == H && r.c == 3 && r.type == DB_PIXEL_U8);

  /* background where nothing is drawn */
  CHECK(is_white(&r, 0, 0) && is_white(&r, W - 1, H - 1) && is_white(&r, 155, 4) && is_white(&r, 45, 75));
  /* line, both ends included, one pixel thick */
  CHECK(is_rgb(&r, 5, 4, 255, 0, 0) && is_rgb(&r, 77, 4, 255, 0, 0) && is_rgb(&r, 150, 4, 255, 0, 0));
  CHECK(is_white(&r, 77, 3) && is_white(&r, 77, 5) && is_white(&r, 151, 4));
  /* outline box: edges blue, inside untouched; filled box: all green */
  CHECK(is_rgb(&r, 5, 75, 0, 0, 255) && is_rgb(&r, 40, 75, 0, 0, 255) && is_rgb(&r, 20, 60, 0, 0, 255) &&
        is_rgb(&r, 20, 90, 0, 0, 255));
  CHECK(is_white(&r, 20, 75) && is_white(&r, 41, 75));
  CHECK(is_rgb(&r, 50, 60, 0, 255, 0) && is_rgb(&r, 55, 65, 0, 255, 0) && is_rgb(&r, 60, 70, 0, 255, 0));
  CHECK(is_white(&r, 61, 65));
  /* half coverage of black over white is mid grey */
  const unsigned char *g = at(&r, 70, 80);
  CHECK_MSG(g[0] >= 127 && g[0] <= 128 && g[1] == g[0] && g[2] == g[0], "grey %d %d %d", g[0], g[1], g[2]);
  /* disc: solid inside, partial on the rim, nothing past it */
  CHECK(is_rgb(&r, 90, 80, 0, 0, 255) && is_rgb(&r, 93, 80, 0, 0, 255));
  CHECK(is_white(&r, 96, 80) && is_white(&r, 90, 86) && is_white(&r, 94, 76));
  const unsigned char *rim = at(&r, 95, 80);
  CHECK_MSG(rim[2] == 255 && rim[0] > 0 && rim[0] < 255, "rim %d %d %d", rim[0], rim[1], rim[2]);

  /* left-aligned text: ink right of x = 10, above the baseline (y = 30; "g" descends a little) */
  inkbox t = ink_in(&r, 0, 5, 75, 59);
  CHECK_MSG(t.n > 30, "%d ink pixels", t.n);
  CHECK_MSG(t.x0 >= 10 && t.x0 <= 13 && t.x1 < 60 && t.y0 >= 30 - 14 && t.y1 <= 30 + 4,
            "ink box x %d..%d y %d..%d", t.x0, t.x1, t.y0, t.y1);
  /* centred text: its ink is balanced about x = 100 */
  t = ink_in(&r, 76, 5, 124, 40);
  CHECK_MSG(t.n > 20 && fabs(t.sx / t.n - 100.0) < 3.0 && t.x0 < 100 && t.x1 > 100, "centre %g", t.sx / t.n);
  /* right-aligned text ends at x = 150 */
  t = ink_in(&r, 100, 38, W - 1, 56);
  CHECK_MSG(t.n > 20 && t.x1 <= 150 && t.x1 >= 146, "right end %d", t.x1);
  /* vertical text reads upwards from y = 95, its glyphs left of x = 130 (the descender of "p" right) */
  t = ink_in(&r, 100, 57, W - 1, H - 1);
  CHECK_MSG(t.n > 10 && t.x1 <= 130 + 4 && t.x0 >= 130 - 13 && t.y1 <= 95 && t.y0 >= 95 - 20 && t.y1 - t.y0 > t.x1 - t.x0,
            "vertical ink box x %d..%d y %d..%d", t.x0, t.x1, t.y0, t.y1);
  /* and no ink anywhere else: the whole image's ink is inside those four boxes */
  int stray = 0;
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) {
      int in_box = (x <= 75 && y >= 5 && y <= 59) || (x >= 76 && x <= 124 && y >= 5 && y <= 40) ||
                   (x >= 100 && y >= 38 && y <= 56) || (x >= 100 && y >= 57);
      if (!in_box && is_ink(&r, x, y) && !(x == 70 && y == 80)) stray++;
    }
  CHECK_MSG(stray == 0, "%d ink pixels outside the text boxes", stray);

  /* failures name the file and leave nothing behind */
  char bad[2300];
  snprintf(bad, sizeof bad, "%s/no-such-folder/p.png", dir);
  err = (daybake_error){0};
  CHECK(db_canvas_write(c, bad, &err) == DAYBAKE_E_IO);
  CHECK_MSG(strstr(err.message, bad) != NULL, "%s", err.message);
  /* the target is a folder: the temporary is written, the rename fails and it is removed */
  char folder[2300];
  snprintf(folder, sizeof folder, "%s/taken.png", dir);
  CHECK(mkdir(folder, 0777) == 0);
  err = (daybake_error){0};
  CHECK(db_canvas_write(c, folder, &err) == DAYBAKE_E_IO);
  CHECK_MSG(strstr(err.message, folder) != NULL, "%s", err.message);
  CHECK(test_temps_left(folder) == 0);
  /* an extension OpenImageIO has no writer for */
  snprintf(bad, sizeof bad, "%s/p.notaformat", dir);
  err = (daybake_error){0};
  CHECK(db_canvas_write(c, bad, &err) != DAYBAKE_OK);
  CHECK_MSG(strstr(err.message, bad) != NULL, "%s", err.message);
  CHECK(!exists(bad) && test_temps_left(bad) == 0);
  db_canvas_free(c);

  err = (daybake_error){0};
  CHECK(db_canvas_create(0, 10, white, &err) == NULL && err.status == DAYBAKE_E_INVALID);
  return test_done();
}
