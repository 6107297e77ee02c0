/* The vectorised hard-shadow line update of sweepfast (sweep_fast.c), written once over a small set
 * of vector macros and included once per instruction set (SSE2, AVX2, AVX-512), so that every width
 * runs the same arithmetic in the same order on every lane: the bytes do not depend on which one a
 * machine has. No FMA (it would round differently); float throughout, as sf_piece_max + sf_finish.
 *
 * Before including, define: SFL_NAME (function name), SFL_ATTR (function attributes), SFL_V (vector
 * type), SFL_M (lane mask type), SFL_N (lanes), the arithmetic SFL_SET1, SFL_LOAD, SFL_STORE,
 * SFL_ADD, SFL_SUB, SFL_MUL, SFL_DIV, SFL_ABS, SFL_ZERO, the comparisons SFL_LT, SFL_GT, SFL_ORD
 * (both operands not NaN) giving masks, and on masks SFL_MAND, SFL_MOR, SFL_MANDNOT (~a & b),
 * SFL_SEL(m, a, b) (a where m), SFL_ONES(m, one) (one where m, else 0), SFL_BITS (the lanes set, as
 * the bits of an unsigned int, lane 0 lowest). The macros are undefined again at the end. */

/* Processes samples [n0, n0 + SFL_N * k) of one line and returns where it stopped. The samples
 * that need an exact walk are appended to mlist[*mcount ...] in ascending order (a list rather
 * than a flag per sample: a line has a few marginal samples among thousands, and storing and then
 * scanning a flag for each cost more than the rare appends). znext is the next line's z, the one
 * height line the sweep has not read before (the others are this line's or the last one's): it
 * is asked for into the cache a line ahead, so that the kernel does not wait for memory on every
 * line (a sixth of its samples in a profile at 4096^2; 5-7% of a one-thread frame of Jacksboro
 * 4096^2 at 20 degrees). */
SFL_ATTR static int SFL_NAME(const sf_frame *f, int n0, int n1, const float *z, const float *za,
                             const float *zb, const float *zab, const float *hp, const float *dp,
                             float *Ho, float *Do, float *Vo, const float *znext, int *mlist, int *mcount) {
  const SFL_V tt = SFL_SET1(f->tt), rise = SFL_SET1(f->rise), curv = SFL_SET1(f->curv);
  const SFL_V none = SFL_SET1(SF_NONE), none_below = SFL_SET1(SF_NONE_BELOW), zero = SFL_ZERO();
  const SFL_V one = SFL_SET1(1.0f), two = SFL_SET1(2.0f), mone = SFL_SET1(-1.0f);
  const SFL_V w = SFL_SET1(f->w), cm1 = SFL_SET1(f->cm1), c0w = SFL_SET1(f->c0), c1w = SFL_SET1(f->c1),
              c2w = SFL_SET1(f->c2);
  const SFL_V far_rise = SFL_SET1(f->far_rise), fca = SFL_SET1(f->far_curv_a), fcb = SFL_SET1(f->far_curv_b);
  const SFL_V ta = SFL_SET1(f->tau_a), tb = SFL_SET1(f->tau_b), tc = SFL_SET1(f->tau_c), dfar = SFL_SET1(f->d_far);
  const SFL_V kk = SFL_SET1((float)f->K);
  int n = n0, mc = *mcount;
  for (; n + SFL_N <= n1; n += SFL_N) {
    __builtin_prefetch(znext + n, 0, 2);
    const SFL_V Z = SFL_LOAD(z + n), ZA = SFL_LOAD(za + n), ZB = SFL_LOAD(zb + n), ZAB = SFL_LOAD(zab + n);
    const SFL_V A = SFL_SUB(ZA, Z), B = SFL_SUB(ZB, Z);
    const SFL_V G = SFL_ADD(SFL_SUB(SFL_SUB(Z, ZA), ZB), ZAB);
    const SFL_V c1s = SFL_ADD(A, SFL_MUL(B, tt));
    const SFL_V c1 = SFL_SUB(c1s, rise);
    const SFL_V c2 = SFL_SUB(SFL_MUL(G, tt), curv);
    /* c0 = 0 at the sample: vb = c0 + (c1 + c2 ub) ub with ub = 1 */
    const SFL_V vb = SFL_ADD(c1, c2);
    const SFL_M neg = SFL_LT(c2, zero);
    const SFL_V den = SFL_SEL(neg, c2, mone);
    const SFL_V uv0 = SFL_DIV(SFL_SUB(zero, c1), SFL_MUL(two, den));
    const SFL_V uv = SFL_SEL(SFL_GT(uv0, zero), SFL_SEL(SFL_LT(uv0, one), uv0, one), one);
    const SFL_V vv = SFL_SEL(neg, SFL_MUL(SFL_ADD(c1, SFL_MUL(c2, uv)), uv), none);
    const SFL_M vbest = SFL_GT(vv, vb);
    SFL_V best = SFL_SEL(vbest, vv, vb);
    const SFL_V bu = SFL_SEL(vbest, uv, one);
    const SFL_M ok = SFL_MAND(SFL_MAND(SFL_ORD(Z, Z), SFL_ORD(ZA, ZA)), SFL_MAND(SFL_ORD(ZB, ZB), SFL_ORD(ZAB, ZAB)));
    best = SFL_SEL(ok, best, none);
    /* sf_finish */
    const SFL_M zok = SFL_ORD(Z, Z);
    const SFL_M nsh = SFL_GT(best, zero);
    const SFL_V near_h = SFL_SEL(zok, SFL_ADD(Z, SFL_SEL(nsh, best, zero)), SFL_SEL(SFL_GT(best, none_below), Z, none));
    const SFL_V near_u = SFL_SEL(nsh, bu, zero);
    const SFL_V Hm1 = SFL_LOAD(hp + n - 1), H0 = SFL_LOAD(hp + n), H1 = SFL_LOAD(hp + n + 1), H2 = SFL_LOAD(hp + n + 2);
    const SFL_V D0 = SFL_LOAD(dp + n), D1 = SFL_LOAD(dp + n + 1);
    const SFL_V hl = SFL_ADD(H0, SFL_MUL(w, SFL_SUB(H1, H0)));
    const SFL_V hc = SFL_ADD(SFL_ADD(SFL_ADD(SFL_MUL(cm1, Hm1), SFL_MUL(c0w, H0)), SFL_MUL(c1w, H1)), SFL_MUL(c2w, H2));
    const SFL_M cub_ok = SFL_MAND(SFL_MAND(SFL_GT(Hm1, none_below), SFL_GT(H0, none_below)),
                                  SFL_MAND(SFL_GT(H1, none_below), SFL_GT(H2, none_below)));
    const SFL_V hi = SFL_SEL(cub_ok, hc, hl);
    const SFL_V di = SFL_ADD(D0, SFL_MUL(w, SFL_SUB(D1, D0)));
    const SFL_V far = SFL_SUB(SFL_SUB(SFL_SUB(hi, far_rise), fca), SFL_MUL(fcb, di));
    const SFL_M fw = SFL_GT(far, near_h);
    SFL_STORE(Ho + n, SFL_SEL(fw, far, SFL_SEL(zok, near_h, none)));
    SFL_STORE(Do + n, SFL_SEL(fw, SFL_ADD(kk, di), near_u));
    const SFL_M fsh = SFL_GT(far, Z);
    SFL_STORE(Vo + n, SFL_ONES(SFL_MANDNOT(SFL_MOR(nsh, fsh), zok), one));
    const SFL_V spread = SFL_SEL(SFL_MOR(SFL_GT(D0, dfar), SFL_GT(D1, dfar)), SFL_ABS(SFL_SUB(H1, H0)), zero);
    const SFL_V bend = SFL_SEL(cub_ok, SFL_ABS(SFL_SUB(hc, hl)), zero);
    const SFL_V margin = SFL_ADD(SFL_ADD(SFL_MUL(ta, spread), SFL_MUL(tc, bend)), tb);
    const SFL_V gap = SFL_ABS(SFL_SUB(far, Z));
    const SFL_M mk = SFL_MANDNOT(nsh, SFL_MAND(zok, SFL_LT(gap, margin)));
    unsigned bits = SFL_BITS(mk);
    while (bits) {
      mlist[mc++] = n + __builtin_ctz(bits);
      bits &= bits - 1;
    }
  }
  *mcount = mc;
  return n;
}

#undef SFL_NAME
#undef SFL_ATTR
#undef SFL_V
#undef SFL_N
#undef SFL_SET1
#undef SFL_LOAD
#undef SFL_STORE
#undef SFL_ADD
#undef SFL_SUB
#undef SFL_MUL
#undef SFL_DIV
#undef SFL_ABS
#undef SFL_M
#undef SFL_MAND
#undef SFL_MOR
#undef SFL_MANDNOT
#undef SFL_SEL
#undef SFL_ONES
#undef SFL_LT
#undef SFL_GT
#undef SFL_ORD
#undef SFL_ZERO
#undef SFL_BITS
