// Fresnel terms of a smooth dielectric boundary, shared by the physics library and the renderer.
#pragma once

namespace sss {

// Unpolarised Fresnel reflectance for light arriving from the outside (index 1) at a boundary
// with relative index eta = n_inside / n_outside, with cos_i = cosine of the incidence angle.
// Exact (Born & Wolf), including total internal reflection when eta < 1.
double fresnel_dielectric(double eta, double cos_i);

// Hemispherical-cosine average of the exact Fresnel reflectance:
//   F_dr(eta) = 2 * integral_0^1 F(eta, mu) mu dmu    (numerical, Gauss-Legendre on [0,1])
double diffuse_fresnel_reflectance_exact(double eta);

// Polynomial fits of F_dr used by Jensen et al. 2001 (Groenhuis et al. 1983 for eta >= 1;
// Egan & Hilgeman for eta < 1).
double diffuse_fresnel_reflectance_fit(double eta);

}  // namespace sss
