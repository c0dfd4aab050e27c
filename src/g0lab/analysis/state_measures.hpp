// Measurements of a specimen's state: wall and Love-Weber stresses, void ratio, coordination
// numbers and fabric. Forces come from the same contact law and history the stepper uses.
#pragma once

#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/state/specimen.hpp"

#include <array>
#include <vector>

namespace g0lab {

struct CoordinationNumber {
  double raw = 0.0;        // 2 C / N
  double mechanical = 0.0; // Thornton: (2C - N1) / (N - N0 - N1)
  int contacts = 0;        // C
  int n0 = 0;              // clumps with no contact of this kind
  int n1 = 0;              // clumps with exactly one
};

// One touching contact as the analysis sees it (walls have clump2 = -1, wall >= 0).
struct ContactRecord {
  int sphere1, sphere2, clump1, clump2, wall;
  Vec3 normal;                 // from body 1 to body 2
  Vec3 force;                  // on body 1
  Vec3 arm1;                   // contact point minus centroid 1
  Vec3 arm2;                   // contact point minus centroid 2 (walls: zero; periodic: of the
                               // image of clump 2 that the contact touches)
  double normal_force;         // Fn >= 0, the Hertz force of the overlap
  double normal_stiffness;     // kn = dFn/d(delta), N/m
  double tangential_stiffness; // no-slip Mindlin kt = 8 G* a, N/m
  Vec3 shift = Vec3::Zero();   // periodic: the shift h n of the image of body 2 it touches
};

struct StateMeasures {
  bool periodic = false; // a periodic cell (no walls)
  // Pa, compressive, per axis; periodic: the diagonal of the Love-Weber stress.
  std::array<double, 3> wall_stress{};
  double mean_stress = 0.0;       // p from the walls
  double deviatoric_stress = 0.0; // q = sigma_z - (sigma_x + sigma_y) / 2 from the walls
  Mat3 love_weber = Mat3::Zero(); // Pa, compressive positive, box (or cell) volume
  double void_ratio = 0.0;
  double solid_fraction = 0.0;
  CoordinationNumber cn_particle; // distinct contacting clump pairs
  CoordinationNumber cn_sphere;   // subsphere-subsphere contacts
  int wall_contacts = 0;
  Mat3 contact_normal_fabric = Mat3::Zero(); // <n n> over clump-clump subsphere contacts
  Mat3 orientation_fabric = Mat3::Zero();    // <e e> over clump long axes (body x)
};

// Every touching contact of the current state.
std::vector<ContactRecord> touching_contacts(const Specimen& specimen, const NeighborList& list);
StateMeasures measure_state(const Specimen& specimen, const NeighborList& list);

// Deviatoric intensity sqrt(3/2 F':F') of a trace-one fabric tensor: 0 isotropic, 1 all aligned.
double deviatoric_intensity(const Mat3& fabric);

} // namespace g0lab

namespace g0lab {
// The contact list of a specimen as stored, with its saved contact history.
NeighborList stored_contacts(const Specimen& specimen, double skin);
// Measures a specimen as stored, building its own contact list.
StateMeasures measure_specimen(const Specimen& specimen, double skin);
} // namespace g0lab
