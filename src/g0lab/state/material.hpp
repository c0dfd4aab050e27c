// Material and contact-law parameters of a specimen (SI units), with the protocol's defaults.
#pragma once

namespace g0lab {

struct Material {
  double density = 2500.0;      // kg/m^3 (before any density scaling)
  double shear_modulus = 29e9;  // Pa, particle G
  double poisson_ratio = 0.15;  // particle nu
  double friction = 0.5;        // clump-clump Coulomb coefficient currently in force
  double wall_friction = 0.0;   // clump-wall Coulomb coefficient
  double local_damping = 0.7;   // alpha of the non-viscous local damping
  double density_scaling = 1.0; // inertia multiplier for quasi-static stages (1 = none)

  // Effective moduli of two spheres of this material (DESIGN.md section 2).
  double effective_young() const { return shear_modulus / (1.0 - poisson_ratio); }
  double effective_shear() const { return shear_modulus / (2.0 * (2.0 - poisson_ratio)); }
};

} // namespace g0lab
