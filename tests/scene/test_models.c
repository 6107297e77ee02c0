/* scene: the optional models are chosen by the documented auto rules, and Earth curvature
 * shortens a cast shadow by the amount d^2 / (2 R_eff) predicts (issue "model only what a scene
 * requires"). */
#include "daybake/daybake.h"
#include "scene/bake_internal.h"
#include "test.h"

static daybake_heightmap flat_map(int w, int h, double dx, float relief) {
  daybake_heightmap hm = {0};
  hm.width = w;
  hm.height = h;
  hm.dx = hm.dy = dx;
  hm.h = calloc((size_t)w * h, sizeof(float));
  hm.hmin = 0;
  hm.hmax = relief;
  return hm;
}

/* Length, in metres west of the spike, of the shadow cast along the middle row. */
static double shadow_length(const daybake_heightmap *hm, double radius, double el, daybake_method m) {
  daybake_trace_options to;
  daybake_trace_options_default(&to);
  to.method = m;
  to.earth_radius_eff_m = radius;
  daybake_tracer *t = NULL;
  daybake_error err = {0};
  float *vis = malloc(sizeof(float) * hm->width * hm->height);
  double len = -1;
  if (daybake_tracer_create(hm, &to, &t, &err) == DAYBAKE_OK &&
      daybake_tracer_shadow(t, 90.0, el, vis, &err) == DAYBAKE_OK) {
    int row = hm->height / 2, spike = hm->width - 1;
    int first_lit = -1;
    for (int i = spike - 1; i >= 0; i--)
      if (vis[(size_t)row * hm->width + i] > 0.5f) { first_lit = i; break; }
    len = (spike - first_lit) * hm->dx;
  } else {
    fprintf(stderr, "trace failed: %s\n", err.message);
  }
  daybake_tracer_destroy(t);
  free(vis);
  return len;
}

int main(void) {
  daybake_error err = {0};
  daybake_scene sc;
  CHECK_OK(daybake_scene_default(&sc, &err), &err);
  daybake_sun_frame frames[3] = {{0}};
  frames[0].pos.elevation_deg = 5;
  frames[1].pos.elevation_deg = 40;
  frames[2].pos.elevation_deg = 60;

  /* A 1 km game tile with 50 m of relief: none of the optional models. */
  daybake_heightmap tile = flat_map(101, 101, 10, 50);
  scene_models m;
  scene_decide_models(&sc, &tile, frames, 3, &m);
  CHECK_MSG(!m.curvature, "%s", m.curvature_why);
  CHECK_MSG(!m.soft, "%s", m.soft_why);
  CHECK(!m.atmosphere && m.channels == 1 && !m.sky_svf);
  CHECK(m.refraction); /* astronomical sun */
  free(tile.h);

  /* A 60 km Alpine DEM (Mont Blanc's extent and relief): curvature always; soft shadows for a
   * low winter sun (median 8 deg: penumbra 1089 m * 2r / sin^2(8) ~ 520 m > one 93 m cell) but
   * not for a high summer sun (median 40 deg: ~25 m < one cell). */
  daybake_heightmap alps = flat_map(647, 647, 92.736, 4356);
  scene_decide_models(&sc, &alps, frames, 3, &m);
  CHECK_MSG(m.curvature, "%s", m.curvature_why);
  CHECK_MSG(!m.soft, "%s", m.soft_why);
  daybake_sun_frame low[3] = {{0}};
  low[0].pos.elevation_deg = 5;
  low[1].pos.elevation_deg = 8;
  low[2].pos.elevation_deg = 10;
  scene_decide_models(&sc, &alps, low, 3, &m);
  CHECK_MSG(m.soft, "%s", m.soft_why);
  /* The threshold itself: drop across the diagonal vs 1% of the relief. */
  double diag = 646 * 92.736 * sqrt(2.0);
  double drop = diag * diag / (2 * 6371008.8 / (1 - 0.13));
  CHECK(drop > 0.01 * 4356);
  alps.hmax = (float)(drop / 0.0099); /* relief just above drop / 1%: curvature stays off */
  scene_decide_models(&sc, &alps, frames, 3, &m);
  CHECK_MSG(!m.curvature, "%s", m.curvature_why);
  /* The seed method has no soft shadows: auto never picks them for it, true is refused. */
  daybake_scene seed_sc = sc;
  CHECK_OK(daybake_scene_set(&seed_sc, "light.method=seed", &err), &err);
  scene_decide_models(&seed_sc, &alps, low, 3, &m);
  CHECK_MSG(!m.soft && strstr(m.soft_why, "seed"), "%s", m.soft_why);
  CHECK_OK(daybake_scene_set(&seed_sc, "light.soft=true", &err), &err);
  CHECK(daybake_scene_validate(&seed_sc, &err) == DAYBAKE_E_INVALID && strstr(err.message, "light.soft"));
  free(alps.h);

  /* Forcing a model on or off wins over auto; keyframed suns never get refraction. */
  CHECK_OK(daybake_scene_set(&sc, "light.curvature=true", &err), &err);
  CHECK_OK(daybake_scene_set(&sc, "light.soft=false", &err), &err);
  CHECK_OK(daybake_scene_set(&sc, "sun.mode=keyframes", &err), &err);
  CHECK_OK(daybake_scene_set(&sc, "light.sun_color=1,0.9,0.8", &err), &err);
  tile = flat_map(101, 101, 10, 50);
  scene_decide_models(&sc, &tile, frames, 3, &m);
  CHECK(m.curvature && !m.soft && !m.refraction);
  CHECK(m.channels == 3 && !m.atmosphere); /* colour, but keyframed: no air mass model */
  CHECK_OK(daybake_scene_set(&sc, "sun.mode=astronomical", &err), &err);
  scene_decide_models(&sc, &tile, frames, 3, &m);
  CHECK(m.atmosphere && m.channels == 3);
  char *json = scene_models_json(&m);
  CHECK(json && strstr(json, "\"curvature\": {\"used\": true") && strstr(json, "\"why\""));
  free(json);
  free(tile.h);

  /* terrain.edge = wrap makes the generated terrain tile: across the wrap it steps like inside. */
  {
    daybake_scene ws;
    CHECK_OK(daybake_scene_default(&ws, &err), &err);
    CHECK_OK(daybake_scene_set(&ws, "terrain.size=96", &err), &err);
    double seam[2];
    for (int wrap = 0; wrap < 2; wrap++) {
      CHECK_OK(daybake_scene_set(&ws, wrap ? "terrain.edge=wrap" : "terrain.edge=open", &err), &err);
      daybake_heightmap g = {0};
      CHECK_OK(scene_load_terrain(&ws, 0, &g, &err), &err);
      double inner = 0, across = 0;
      for (int j = 0; g.h && j < g.height; j++) {
        const float *r = g.h + (size_t)j * g.width;
        for (int i = 1; i < g.width; i++) inner = fmax(inner, fabs(r[i] - r[i - 1]));
        across = fmax(across, fabs(r[0] - r[g.width - 1]));
      }
      seam[wrap] = inner > 0 ? across / inner : 0;
      daybake_heightmap_free(&g);
    }
    CHECK_MSG(seam[1] <= 1.5, "wrap: seam step %.2f x the largest interior step", seam[1]);
    CHECK_MSG(seam[0] > 1.5, "open: seam step only %.2f x the largest interior step", seam[0]);
  }

  /* Curvature: a 100 km flat map with a 1000 m spike at its east end, sun in the east at 1 deg.
   * Flat: L = H / tan(e). Curved: the target drops by L^2 / (2 R), so the shadow ends where
   * L tan(e) + L^2 / (2 R) = H. */
  const double H = 1000, el = 1.0, R = 6371008.8 / (1 - 0.13), dx = 100;
  daybake_heightmap spike = flat_map(1001, 5, dx, (float)H);
  for (int j = 0; j < 5; j++) spike.h[(size_t)j * 1001 + 1000] = (float)H;
  double te = tan(el * 3.14159265358979323846 / 180);
  double flat_expect = H / te;
  double curved_expect = R * (-te + sqrt(te * te + 2 * H / R));
  const daybake_method methods[] = {DAYBAKE_METHOD_REFERENCE, DAYBAKE_METHOD_SWEEP};
  for (int k = 0; k < 2; k++) {
    double flat = shadow_length(&spike, 0, el, methods[k]);
    double curved = shadow_length(&spike, R, el, methods[k]);
    fprintf(stderr, "%s: flat %.0f m (expect %.0f), curved %.0f m (expect %.0f)\n",
            daybake_method_name(methods[k]), flat, flat_expect, curved, curved_expect);
    /* The bilinear ramp of the last cell moves the edge by at most a cell or two. */
    CHECK_NEAR(flat, flat_expect, 2 * dx);
    CHECK_NEAR(curved, curved_expect, 2 * dx);
    CHECK(flat - curved > 8000); /* ~9.1 km shorter */
  }
  free(spike.h);
  return test_done();
}
