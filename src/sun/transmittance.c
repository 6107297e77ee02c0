/* Clear-sky transmittance of the direct sun per RGB channel: how much dimmer and warmer the sun
 * gets as its light crosses more air (Kasten & Young air mass, Rayleigh + Angstrom aerosol). */
#include <math.h>

#include "core/internal.h"
#include "daybake/sun.h"

/* Kasten & Young (1989), "Revised optical air mass tables and approximation formula", Applied
 * Optics 28(22): m = 1 / (sin h + 0.50572 (h + 6.07995)^-1.6364), h the true elevation in
 * degrees. Finite (about 38) at h = 0, which is why it is used rather than 1/sin h. */
static double air_mass_kasten_young(double h_deg) {
  return 1.0 / (sin(db_rad(h_deg)) + 0.50572 * pow(h_deg + 6.07995, -1.6364));
}

/* Rayleigh optical depth of the whole atmosphere at sea level for wavelength lambda (um):
 * tau = 0.008569 lambda^-4 (1 + 0.0113 lambda^-2 + 0.00013 lambda^-4) (Hansen & Travis 1974, as
 * used by Bodhaine et al. 1999 for a standard atmosphere). */
static double rayleigh_tau(double lambda_um) {
  double l2 = lambda_um * lambda_um, l4 = l2 * l2;
  return 0.008569 / l4 * (1.0 + 0.0113 / l2 + 0.00013 / l4);
}

/* Angstrom's aerosol optical depth tau = beta lambda^-alpha with alpha = 1.3 and beta from the
 * turbidity T as in Preetham, Shirley & Smits (1999): beta = 0.04608365822050 T - 0.04586025928522
 * (T = 2 very clear, 3 clear, 6 hazy; beta is clamped at 0 for T below 1). */
static double aerosol_tau(double lambda_um, double turbidity) {
  double beta = 0.04608365822050 * turbidity - 0.04586025928522;
  if (beta < 0.0) beta = 0.0;
  return beta * pow(lambda_um, -1.3);
}

/* Representative wavelengths (um) of the linear Rec.709 R, G, B channels. */
static const double CHANNEL_UM[3] = {0.61, 0.55, 0.465};

void daybake_sun_transmittance(double elevation_deg, double site_elevation_m, double turbidity,
                               double rgb[3]) {
  if (!(elevation_deg > 0.0) || !isfinite(turbidity)) {
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    return;
  }
  if (elevation_deg > 90.0) elevation_deg = 90.0;
  double m = air_mass_kasten_young(elevation_deg);
  double m_zenith = air_mass_kasten_young(90.0);
  /* Rayleigh scales with the air column above the site: p/p0 = exp(-z / 8434.5 m) (the scale
   * height used with Kasten's air mass in the ESRA clear-sky model). Aerosols are left at the
   * sea-level depth: they sit mostly in the lowest kilometres and the turbidity describes them. */
  double p_ratio = isfinite(site_elevation_m) ? exp(-site_elevation_m / 8434.5) : 1.0;
  for (int c = 0; c < 3; c++) {
    double tr = rayleigh_tau(CHANNEL_UM[c]), ta = aerosol_tau(CHANNEL_UM[c], turbidity);
    double t = exp(-m * (p_ratio * tr + ta));
    double t_ref = exp(-m_zenith * (tr + ta)); /* zenith at sea level: the normalisation */
    rgb[c] = t / t_ref;
  }
}

/* Earth-Sun distance in AU from the Astronomical Almanac's low-precision formula (accurate to
 * about 0.0003 AU): r = 1.00014 - 0.01671 cos g - 0.00014 cos 2g, with the mean anomaly
 * g = 357.529 + 0.98560028 n degrees, n days from J2000.0 (2000-01-01T12:00Z, Unix 946728000). */
static double earth_sun_au(double utc) {
  double n = (utc - 946728000.0) / 86400.0;
  double g = db_rad(357.529 + 0.98560028 * n);
  return 1.00014 - 0.01671 * cos(g) - 0.00014 * cos(2 * g);
}

double daybake_sun_direct_normal(double utc, double elevation_deg, double site_elevation_m, double turbidity) {
  if (!(elevation_deg > 0.0) || !isfinite(turbidity)) return 0.0;
  if (elevation_deg > 90.0) elevation_deg = 90.0;
  double m = air_mass_kasten_young(elevation_deg);
  double p_ratio = isfinite(site_elevation_m) ? exp(-site_elevation_m / 8434.5) : 1.0;
  double t = 0.0;
  for (int c = 0; c < 3; c++)
    t += exp(-m * (p_ratio * rayleigh_tau(CHANNEL_UM[c]) + aerosol_tau(CHANNEL_UM[c], turbidity))) / 3.0;
  double r = earth_sun_au(utc);
  return DAYBAKE_SOLAR_CONSTANT_WM2 / (r * r) * t;
}
