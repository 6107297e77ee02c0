// OpenImageIO ImageBufAlgo adapter behind oiio_draw.h: the drawing canvas of the bench plot's
// PNG form. Exceptions never cross into C: entry points that can fail catch them and report.
#include "cli/oiio_draw.h"

#include <OpenImageIO/imagebufalgo.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "core/internal.h"
#include "encode/oiio_image.h"

// RGBA float with alpha kept at 1: ImageBufAlgo draws "over" only on images with an alpha
// channel, which is what lets a partial coverage blend. Single-threaded calls: the primitives
// are tiny and the pool's start-up would cost more than the drawing.
struct db_canvas {
  OIIO::ImageBuf buf;
};

namespace {

// Premultiplied, as ImageBufAlgo's "over" expects.
void colour_over(float out[4], db_rgb c, float a) {
  out[0] = c.r * a; out[1] = c.g * a; out[2] = c.b * a; out[3] = a;
}

std::string exception_text(const char *what) {
  return std::string("OpenImageIO: ") + what;
}

}  // namespace

extern "C" {

db_canvas *db_canvas_create(int width, int height, db_rgb background, daybake_error *err) {
  if (width < 1 || height < 1 || width > 1 << 15 || height > 1 << 15) {
    db_fail(err, DAYBAKE_E_INVALID, "canvas %dx%d: width and height must be 1..32768", width, height);
    return nullptr;
  }
  try {
    db_canvas *c = new db_canvas;
    c->buf.reset(OIIO::ImageSpec(width, height, 4, OIIO::TypeDesc::FLOAT), OIIO::InitializePixels::No);
    float bg[4] = {background.r, background.g, background.b, 1.0f};
    OIIO::ImageBufAlgo::fill(c->buf, bg, OIIO::ROI(), 1);
    return c;
  } catch (const std::exception &e) {
    db_fail(err, DAYBAKE_E_NOMEM, "canvas %dx%d: %s", width, height, exception_text(e.what()).c_str());
    return nullptr;
  }
}

void db_canvas_free(db_canvas *c) { delete c; }

void db_canvas_line(db_canvas *c, int x0, int y0, int x1, int y1, db_rgb colour) {
  float px[4];
  colour_over(px, colour, 1.0f);
  OIIO::ImageBufAlgo::render_line(c->buf, x0, y0, x1, y1, px, false, OIIO::ROI(), 1);
}

void db_canvas_box(db_canvas *c, int x0, int y0, int x1, int y1, db_rgb colour, int fill) {
  float px[4];
  colour_over(px, colour, 1.0f);
  OIIO::ImageBufAlgo::render_box(c->buf, x0, y0, x1, y1, px, fill != 0, OIIO::ROI(), 1);
}

void db_canvas_point(db_canvas *c, int x, int y, db_rgb colour, float coverage) {
  if (!(coverage > 0.0f)) return;
  const OIIO::ImageSpec &spec = c->buf.spec();
  if (x < 0 || y < 0 || x >= spec.width || y >= spec.height) return;
  float px[4];
  colour_over(px, colour, coverage < 1.0f ? coverage : 1.0f);
  OIIO::ImageBufAlgo::render_point(c->buf, x, y, px, OIIO::ROI(), 1);
}

void db_canvas_disc(db_canvas *c, double cx, double cy, double radius, db_rgb colour) {
  const int n = 4;
  int x0 = (int)std::floor(cx - radius), x1 = (int)std::ceil(cx + radius);
  int y0 = (int)std::floor(cy - radius), y1 = (int)std::ceil(cy + radius);
  for (int y = y0; y <= y1; y++) {
    for (int x = x0; x <= x1; x++) {
      int inside = 0;
      for (int j = 0; j < n; j++) {
        for (int i = 0; i < n; i++) {
          double dx = x + (i + 0.5) / n - 0.5 - cx, dy = y + (j + 0.5) / n - 0.5 - cy;
          inside += dx * dx + dy * dy <= radius * radius;
        }
      }
      db_canvas_point(c, x, y, colour, (float)inside / (float)(n * n));
    }
  }
}

daybake_status db_canvas_text(db_canvas *c, int x, int y, const char *text, int size, db_rgb colour,
                              db_text_align align, int vertical, daybake_error *err) {
  if (!text || !*text) return DAYBAKE_OK;
  try {
    float ink[4];
    colour_over(ink, colour, 1.0f);
    OIIO::ROI box = OIIO::ImageBufAlgo::text_size(text, size, DB_CANVAS_FONT);
    if (!box.defined()) {
      OIIO::geterror();
      return db_fail(err, DAYBAKE_E_UNSUPPORTED,
                     "font %s: OpenImageIO cannot find it (Debian: fonts-dejavu-core; $OPENIMAGEIO_FONTS "
                     "adds folders to search)", DB_CANVAS_FONT);
    }
    // The same alignment render_text applies, so both orientations place text alike.
    int shift = align == DB_TEXT_CENTER ? -(box.width() / 2 + box.xbegin)
              : align == DB_TEXT_RIGHT ? -(box.width() + box.xbegin) : 0;
    if (!vertical) {
      if (!OIIO::ImageBufAlgo::render_text(c->buf, x + shift, y, text, size, DB_CANVAS_FONT, ink,
                                           OIIO::ImageBufAlgo::TextAlignX::Left,
                                           OIIO::ImageBufAlgo::TextAlignY::Baseline, 0, OIIO::ROI(), 1)) {
        return db_fail(err, DAYBAKE_E_IO, "text '%s': %s", text, c->buf.geterror().c_str());
      }
      return DAYBAKE_OK;
    }
    // Upright on a transparent strip (premultiplied coverage), then each pixel turned onto the
    // canvas: along the text (s) goes up, below the baseline (t) goes right.
    OIIO::ImageBuf strip(OIIO::ImageSpec(box.width(), box.height(), 4, OIIO::TypeDesc::FLOAT));
    OIIO::ImageBufAlgo::zero(strip, OIIO::ROI(), 1);
    if (!OIIO::ImageBufAlgo::render_text(strip, -box.xbegin, -box.ybegin, text, size, DB_CANVAS_FONT, ink,
                                         OIIO::ImageBufAlgo::TextAlignX::Left,
                                         OIIO::ImageBufAlgo::TextAlignY::Baseline, 0, OIIO::ROI(), 1)) {
      return db_fail(err, DAYBAKE_E_IO, "text '%s': %s", text, strip.geterror().c_str());
    }
    for (OIIO::ImageBuf::ConstIterator<float> p(strip); !p.done(); ++p) {
      if (!(p[3] > 0.0f)) continue;
      int s = p.x() + box.xbegin + shift, t = p.y() + box.ybegin;
      float px[4] = {p[0], p[1], p[2], p[3]};
      OIIO::ImageBufAlgo::render_point(c->buf, x + t, y - s, px, OIIO::ROI(), 1);
    }
    return DAYBAKE_OK;
  } catch (const std::exception &e) {
    return db_fail(err, DAYBAKE_E_INTERNAL, "text '%s': %s", text, exception_text(e.what()).c_str());
  }
}

daybake_status db_canvas_write(const db_canvas *c, const char *path, daybake_error *err) {
  try {
    const OIIO::ImageSpec &spec = c->buf.spec();
    std::vector<unsigned char> rgb((size_t)spec.width * (size_t)spec.height * 3);
    if (!c->buf.get_pixels(OIIO::ROI(0, spec.width, 0, spec.height, 0, 1, 0, 3), OIIO::TypeDesc::UINT8,
                           rgb.data())) {
      return db_fail(err, DAYBAKE_E_INTERNAL, "%s: cannot read the canvas back: %s", path,
                     c->buf.geterror().c_str());
    }
    db_image im{};
    im.width = spec.width;
    im.height = spec.height;
    im.channels = 3;
    im.type = DB_PIXEL_U8;
    im.pixels = rgb.data();
    return db_image_write_atomic(path, &im, 1, nullptr, nullptr, nullptr, err);
  } catch (const std::exception &e) {
    return db_fail(err, DAYBAKE_E_NOMEM, "%s: %s", path, exception_text(e.what()).c_str());
  }
}

}  // extern "C"
