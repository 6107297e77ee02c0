/* Float -> uint8/uint16/half conversion and grey -> RGBA expansion for the frame sinks. */
#include <string.h>

#include "encode/quantize.h"

/* [0, 1] to 0..max: (double)v * max + 0.5 rounded down, computed in double, which keeps it exact
 * enough that the floor is the correctly rounded result. v is clamped to [0, 1] first (NaN to 0),
 * which gives 0 below and max above as the definition does (0.5 and max + 0.5 round down to them),
 * and a positive double's truncation is its floor: the cast gives floor()'s value with no libm
 * call. The clamp compares the float's bits as an integer (positive floats order as their bits
 * do), so no sample branches and the bulk loops vectorise. */
static inline int quantize_unit(float v, double max) {
  uint32_t x;
  memcpy(&x, &v, sizeof x);
  x &= 0u - (uint32_t)(x <= 0x7f800000u); /* negative (sign set), -0 and NaN: +0 */
  x = x < 0x3f800000u ? x : 0x3f800000u;  /* 1 and above, +inf */
  float c;
  memcpy(&c, &x, sizeof c);
  return (int)((double)c * max + 0.5);
}

uint8_t db_quantize_u8_one(float v) { return (uint8_t)quantize_unit(v, 255.0); }
uint16_t db_quantize_u16_one(float v) { return (uint16_t)quantize_unit(v, 65535.0); }

void db_quantize_u8(const float *src, size_t count, uint8_t *dst) {
  for (size_t i = 0; i < count; i++) dst[i] = (uint8_t)quantize_unit(src[i], 255.0);
}

void db_quantize_u16(const float *src, size_t count, uint16_t *dst) {
  for (size_t i = 0; i < count; i++) dst[i] = (uint16_t)quantize_unit(src[i], 65535.0);
}

/* |x| (the float's bits without the sign) is a normal half's: 2^-14 <= |v| < 2^16. */
static inline int half_is_normal(uint32_t a) { return a - 0x38800000u < 0x47800000u - 0x38800000u; }

/* The half of a float whose magnitude a normal half holds (any other gives a wrong value): the
 * exponent rebased from 127 to 15 (b >> 13 = e << 10 | man >> 13) and rounded to nearest even in
 * one add, whose carry may reach the exponent (up to inf), as it must. */
static inline uint16_t half_of_normal(uint32_t x) {
  uint32_t b = (x & 0x7fffffffu) - 0x38000000u;
  return (uint16_t)(((x >> 16) & 0x8000u) | ((b + 0xfffu + ((b >> 13) & 1u)) >> 13));
}

/* Every other float: zero, subnormal halves, overflow, inf and NaN. */
static uint16_t half_of_other(uint32_t x) {
  uint32_t sign = (x >> 16) & 0x8000u;
  uint32_t exp = (x >> 23) & 0xffu;
  uint32_t man = x & 0x7fffffu;
  if (exp == 0xffu) { /* inf or NaN; keep NaN quiet and non-zero */
    if (man) return (uint16_t)(sign | 0x7e00u | (man >> 13));
    return (uint16_t)(sign | 0x7c00u);
  }
  int e = (int)exp - 127 + 15;
  if (e >= 31) return (uint16_t)(sign | 0x7c00u); /* overflow */
  if (e <= 0) {
    /* subnormal half (or zero): shift the full significand (with its hidden bit) right */
    if (e < -10) return (uint16_t)sign; /* below half the smallest subnormal: rounds to 0 */
    uint32_t m = man | 0x800000u;
    int shift = 14 - e; /* 24-bit significand -> 10-bit subnormal field */
    uint32_t h = m >> shift;
    uint32_t rem = m & ((1u << shift) - 1u);
    uint32_t half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1u))) h++;
    return (uint16_t)(sign | h); /* a carry into bit 10 correctly gives the smallest normal */
  }
  return half_of_normal(x); /* not reached: a normal half */
}

uint16_t db_float_to_half(float v) {
  uint32_t x;
  memcpy(&x, &v, sizeof x);
  return half_is_normal(x & 0x7fffffffu) ? half_of_normal(x) : half_of_other(x);
}

/* A block at a time: the normal path for every sample (a loop without branches, which
 * vectorises), then, only in a block that has any, the other samples again. Lightmap values are
 * normal halves but exact zeros. */
#define HALF_BLOCK 256
void db_quantize_half(const float *src, size_t count, uint16_t *dst) {
  for (size_t i0 = 0; i0 < count; i0 += HALF_BLOCK) {
    size_t n = count - i0 < HALF_BLOCK ? count - i0 : HALF_BLOCK;
    const float *s = src + i0;
    uint16_t *d = dst + i0;
    unsigned others = 0;
    for (size_t i = 0; i < n; i++) {
      uint32_t x;
      memcpy(&x, &s[i], sizeof x);
      others |= (unsigned)!half_is_normal(x & 0x7fffffffu);
      d[i] = half_of_normal(x);
    }
    if (!others) continue;
    for (size_t i = 0; i < n; i++) {
      uint32_t x;
      memcpy(&x, &s[i], sizeof x);
      if (!half_is_normal(x & 0x7fffffffu)) d[i] = half_of_other(x);
    }
  }
}

float db_half_to_float(uint16_t h) {
  uint32_t sign = ((uint32_t)h & 0x8000u) << 16;
  uint32_t exp = ((uint32_t)h >> 10) & 0x1fu;
  uint32_t man = (uint32_t)h & 0x3ffu;
  uint32_t x;
  if (exp == 0x1fu) x = sign | 0x7f800000u | (man << 13);
  else if (exp == 0) {
    if (!man) x = sign;
    else { /* normalise the subnormal */
      int e = -1;
      do { man <<= 1; e++; } while (!(man & 0x400u));
      x = sign | ((uint32_t)(127 - 15 - e) << 23) | ((man & 0x3ffu) << 13);
    }
  } else x = sign | ((exp + 127 - 15) << 23) | (man << 13);
  float v;
  memcpy(&v, &x, sizeof v);
  return v;
}


void db_expand_rgba(const float *src, size_t count, int channels, float *dst) {
  for (size_t i = 0; i < count; i++) {
    float *d = dst + 4 * i;
    if (channels == 1) { d[0] = d[1] = d[2] = src[i]; d[3] = 1.0f; }
    else if (channels == 3) { d[0] = src[3 * i]; d[1] = src[3 * i + 1]; d[2] = src[3 * i + 2]; d[3] = 1.0f; }
    else memcpy(d, src + 4 * i, 4 * sizeof *d);
  }
}
