/* Quantisation edge values: rounding, clamping, NaN, and binary16 rounding to nearest even. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "encode/quantize.h"
#include "test.h"

static float bits_float(uint32_t x) { float f; memcpy(&f, &x, sizeof f); return f; }

/* The definitions quantize.c computes faster (a cast for floor, a one-add path for normal halves):
 * the bytes of every file must stay these. */
static uint8_t ref_u8(float v) { return !(v > 0.0f) ? 0 : v >= 1.0f ? 255 : (uint8_t)floor((double)v * 255.0 + 0.5); }
static uint16_t ref_u16(float v) {
  return !(v > 0.0f) ? 0 : v >= 1.0f ? 65535 : (uint16_t)floor((double)v * 65535.0 + 0.5);
}
static uint16_t ref_half(float v) {
  uint32_t x;
  memcpy(&x, &v, sizeof x);
  uint32_t sign = (x >> 16) & 0x8000u, exp = (x >> 23) & 0xffu, man = x & 0x7fffffu;
  if (exp == 0xffu) return (uint16_t)(man ? sign | 0x7e00u | (man >> 13) : sign | 0x7c00u);
  int e = (int)exp - 127 + 15;
  if (e >= 31) return (uint16_t)(sign | 0x7c00u);
  if (e <= 0) {
    if (e < -10) return (uint16_t)sign;
    uint32_t m = man | 0x800000u;
    int shift = 14 - e;
    uint32_t h = m >> shift, rem = m & ((1u << shift) - 1u), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1u))) h++;
    return (uint16_t)(sign | h);
  }
  uint32_t h = ((uint32_t)e << 10) | (man >> 13), rem = man & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) h++;
  return (uint16_t)(sign | h);
}

int main(void) {
  CHECK(db_quantize_u8_one(0.0f) == 0);
  CHECK(db_quantize_u8_one(1.0f) == 255);
  CHECK(db_quantize_u8_one(-0.5f) == 0);
  CHECK(db_quantize_u8_one(7.0f) == 255);
  CHECK(db_quantize_u8_one(NAN) == 0);
  CHECK(db_quantize_u8_one(INFINITY) == 255);
  CHECK(db_quantize_u8_one(-INFINITY) == 0);
  CHECK(db_quantize_u8_one(0.5f) == 128);           /* 127.5 rounds up */
  CHECK(db_quantize_u8_one(0.5f / 255.0f) == 1);    /* just at the first step's midpoint (float above) */
  CHECK(db_quantize_u8_one(0.49f / 255.0f) == 0);
  CHECK(db_quantize_u8_one(128.0f / 255.0f) == 128);
  for (int k = 0; k <= 255; k++) CHECK(db_quantize_u8_one((float)k / 255.0f) == k);
  CHECK(db_quantize_u16_one(1.0f) == 65535);
  CHECK(db_quantize_u16_one(NAN) == 0);
  CHECK(db_quantize_u16_one(0.5f) == 32768);
  CHECK(db_quantize_u16_one(1e-6f) == 0);           /* 0.0655 */
  CHECK(db_quantize_u16_one(1e-5f) == 1);           /* 0.655 */
  for (int k = 0; k <= 65535; k += 97) CHECK(db_quantize_u16_one((float)k / 65535.0f) == k);

  /* binary16 */
  CHECK(db_float_to_half(0.0f) == 0x0000);
  CHECK(db_float_to_half(-0.0f) == 0x8000);
  CHECK(db_float_to_half(1.0f) == 0x3c00);
  CHECK(db_float_to_half(0.5f) == 0x3800);
  CHECK(db_float_to_half(-2.0f) == 0xc000);
  CHECK(db_float_to_half(65504.0f) == 0x7bff);
  CHECK(db_float_to_half(65520.0f) == 0x7c00);      /* halfway to the next: even is inf */
  CHECK(db_float_to_half(65519.0f) == 0x7bff);
  CHECK(db_float_to_half(1e9f) == 0x7c00);
  CHECK(db_float_to_half(INFINITY) == 0x7c00);
  CHECK(db_float_to_half(-INFINITY) == 0xfc00);
  uint16_t hn = db_float_to_half(NAN);
  CHECK((hn & 0x7c00) == 0x7c00 && (hn & 0x3ff) != 0);
  CHECK(db_float_to_half(bits_float(0x33800000u)) == 0x0001); /* 2^-24, smallest subnormal */
  CHECK(db_float_to_half(bits_float(0x33000000u)) == 0x0000); /* 2^-25: tie, rounds to even 0 */
  CHECK(db_float_to_half(bits_float(0x33000001u)) == 0x0001); /* just above the tie */
  CHECK(db_float_to_half(bits_float(0x33c00000u)) == 0x0002); /* 1.5 * 2^-24: tie -> even 2 */
  CHECK(db_float_to_half(bits_float(0x38800000u)) == 0x0400); /* 2^-14, smallest normal */
  CHECK(db_float_to_half(bits_float(0x387fc000u)) == 0x03ff); /* largest subnormal */
  CHECK(db_float_to_half(bits_float(0x387fdfffu)) == 0x03ff); /* just below its tie */
  CHECK(db_float_to_half(bits_float(0x387fe000u)) == 0x0400); /* the tie rounds up (even) */
  /* 1 + 2^-11 is the tie between 1 and 1 + 2^-10: rounds to even (1.0) */
  CHECK(db_float_to_half(1.0f + 1.0f / 2048.0f) == 0x3c00);
  CHECK(db_float_to_half(1.0f + 3.0f / 2048.0f) == 0x3c02);   /* tie between 0x3c01 and 0x3c02 */
  CHECK(db_float_to_half(1.0f + 1.0f / 2048.0f + 1.0f / 65536.0f) == 0x3c01);

  /* every finite half survives half -> float -> half */
  int bad = 0;
  for (uint32_t h = 0; h < 65536; h++) {
    if ((h & 0x7c00) == 0x7c00 && (h & 0x3ff)) continue;
    if (db_float_to_half(db_half_to_float((uint16_t)h)) != h) bad++;
  }
  CHECK_MSG(bad == 0, "%d halves do not round-trip", bad);
  CHECK(db_half_to_float(0x0001) == bits_float(0x33800000u));
  CHECK(db_half_to_float(0x3555) > 0.3332f && db_half_to_float(0x3555) < 0.3334f);

#ifdef __FLT16_MAX__
  /* the compiler's own conversion (libgcc, round to nearest even) over a sweep of floats */
  int diff = 0;
  for (uint32_t x = 0; x < 0x7f800000u; x += 0x1011u) {
    float f = bits_float(x);
    _Float16 c = (_Float16)f;
    uint16_t cb;
    memcpy(&cb, &c, 2);
    if (db_float_to_half(f) != cb) diff++;
  }
  CHECK_MSG(diff == 0, "%d floats convert unlike the compiler's _Float16", diff);
#endif

  /* Against the definitions: a sweep of every sign and exponent, every float of [0, 1] that is a
   * multiple of 2^-16 apart, and the bulk calls the sinks use. (All 2^32 floats agreed when the
   * fast paths were written; that run takes a minute.) */
  int off8 = 0, off16 = 0, offh = 0;
  for (uint64_t x = 0; x <= 0xffffffffu; x += 0x1011u) {
    float f = bits_float((uint32_t)x);
    off8 += db_quantize_u8_one(f) != ref_u8(f);
    off16 += db_quantize_u16_one(f) != ref_u16(f);
    offh += db_float_to_half(f) != ref_half(f);
  }
  enum { SWEEP = 65537 };
  static float unit[SWEEP];
  static uint8_t q8[SWEEP];
  static uint16_t q16[SWEEP], qh[SWEEP];
  for (int k = 0; k < SWEEP; k++) unit[k] = (float)k / 65536.0f;
  db_quantize_u8(unit, SWEEP, q8);
  db_quantize_u16(unit, SWEEP, q16);
  db_quantize_half(unit, SWEEP, qh);
  for (int k = 0; k < SWEEP; k++) {
    off8 += q8[k] != ref_u8(unit[k]);
    off16 += q16[k] != ref_u16(unit[k]);
    offh += qh[k] != ref_half(unit[k]);
  }
  CHECK_MSG(off8 == 0 && off16 == 0 && offh == 0, "u8 %d, u16 %d, half %d values differ from the definitions", off8,
            off16, offh);

  float grey[2] = {0.25f, 0.75f}, rgba[8];
  db_expand_rgba(grey, 2, 1, rgba);
  CHECK(rgba[0] == 0.25f && rgba[1] == 0.25f && rgba[2] == 0.25f && rgba[3] == 1.0f);
  CHECK(rgba[4] == 0.75f && rgba[7] == 1.0f);
  float rgb[3] = {0.1f, 0.2f, 0.3f};
  db_expand_rgba(rgb, 1, 3, rgba);
  CHECK(rgba[0] == 0.1f && rgba[1] == 0.2f && rgba[2] == 0.3f && rgba[3] == 1.0f);
  return test_done();
}
