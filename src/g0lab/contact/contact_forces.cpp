#include "g0lab/contact/contact_forces.hpp"

#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/contact/pair_batch.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/neighbor/pair_traversal.hpp"

#include <type_traits>
#include <utility>

namespace g0lab {

ForceStats ContactForces::compute(Specimen& specimen, NeighborList& list, double dt, bool measure,
                                  const OwnClumpPass& then_own_clumps) {
  auto& clumps = specimen.clumps;
  const auto& sph = specimen.spheres;
  const int nc = static_cast<int>(clumps.size());
  const int threads = thread_count();
  const double e_star = specimen.material.effective_young();
  const double g_star = specimen.material.effective_shear();
  const double mu = specimen.material.friction;
  deferred_.resize(threads);
  walls_.resize(list.wall_sphere.size());
  if (measure)
    clump_force_sum_.resize(nc);
  if (specimen.cell) {
    for (int t = 0; t < cell_terms; ++t) {
      cell_sums_[t].resize(nc);
      cell_sum_arrays_[t] = cell_sums_[t].data();
    }
  }
  if (static_cast<int>(busy_seconds_.size()) != threads) {
    busy_seconds_.assign(threads, 0.0);
    timed_calls_ = 0;
  }
  if (specimen.cell && list.image.size() != list.partner.size())
    throw RunError("contact forces: the neighbour list was built without the periodic cell");
  if (specimen.cell)
    for (int code = 0; code < PeriodicCell::images; ++code) {
      image_shift_[code] = specimen.cell->shift(code);
      image_velocity_[code] = specimen.cell->shift_rate(code);
    }
  int contacts = 0, sliding = 0;

#pragma omp parallel reduction(+ : contacts, sliding)
  {
    const double start = wall_clock_seconds();
    // Each thread owns the clumps of its rows. Single-threaded, a clump receives its shares in
    // row order, then from its walls; the same order holds on any split: a thread adds straight
    // only to its clumps from direct_from on, which no earlier row touches, and defers every
    // other share (to a later thread's clump, or to one of its own below direct_from) to its
    // list, which the owners replay in thread order after the loops. Forces are then the same
    // bits on any thread count and split, which lets the split follow the cores' speed.
    const int t = thread_id(), team = team_size();
    const auto [first_row, last_row] = list.thread_rows(t, team);
    const auto [first_clump, end_clump] = list.thread_clumps(t, team);
    Vec3 *force = clumps.force.data(), *torque = clumps.torque.data();
    deferred_[t].clear();
    const ThreadShares shares{
        force,
        torque,
        reset_owned_clumps(specimen, list, first_row, first_clump, end_clump, measure),
        end_clump,
        &deferred_[t],
        measure ? clump_force_sum_.data() : nullptr,
        specimen.cell ? cell_sum_arrays_.data() : nullptr,
        full_cell_step(specimen, measure)};

    contact::PairBatch batch;
    const contact::PairLaw law{e_star, g_star, mu, dt};
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "resolve reads vectors as 3 doubles");
    const auto doubles = [](const std::vector<Vec3>& v) {
      return reinterpret_cast<const double*>(v.data());
    };
    const contact::PairSources sources{
        sph.radius.data(),        doubles(sph.arm),
        doubles(clumps.velocity), doubles(clumps.angular_velocity),
        doubles(list.shear),      reinterpret_cast<const double*>(image_velocity_.data())};
    // Untouched entries cost one distance test; a touching pair goes to the batch's next
    // lane, and a broken contact forgets its history (one that touched since the last build).
    // A periodic specimen's pairs reach the image of j that the entry names: one pass or the
    // other for the whole call, so that the walled pass has no image to look up (and within the
    // periodic pass, rows without entries across the faces take the walled arithmetic).
    const Vec3* position = sph.position.data();
    const double* radius = sph.radius.data();
    const int* row_start = list.row_start.data();
    const int* partner = list.partner.data();
    const std::uint8_t* image = list.image.data();
    const std::uint8_t* crosses = list.row_crosses_faces.data();
    const Vec3* shift = image_shift_.data();
    Vec3* shear = list.shear.data();
    std::uint8_t* may_hold_shear = list.may_hold_shear.data();
    const int* clump = sph.clump.data();
    // `equal`: every subsphere has one radius; `spheres`: and each is its clump's centred sphere.
    const auto pair_pass = [&](auto periodic, auto equal, auto spheres) {
      constexpr bool images = decltype(periodic)::value;
      constexpr bool equal_radii = decltype(equal)::value;
      bool batch_crosses_faces = false; // some row of the batch has entries across the faces
      const auto flush = [&] {
        constexpr bool sphere_packing = decltype(spheres)::value;
        // `shifted`: the pairs' images move (a batch of rows inside the cell takes the walled
        // law: their image velocities are zero, the same bits); `full`: the pairs' shares of
        // the cell's stiffness too, only on a full cell step.
        const auto resolve_and_add = [&](auto shifted, auto full) {
          constexpr bool with_images = decltype(shifted)::value;
          constexpr bool stiffness = decltype(full)::value;
          contact::resolve<with_images, sphere_packing, stiffness>(batch, law, sources);
          return add_batch_forces<images, stiffness>(specimen, list, batch, law, shares);
        };
        constexpr std::false_type no_images, not_full;
        BatchCounts counts;
        if (images && shares.full_cell)
          counts = resolve_and_add(periodic, std::true_type{});
        else if (images && batch_crosses_faces)
          counts = resolve_and_add(periodic, not_full);
        else
          counts = resolve_and_add(no_images, not_full);
        batch_crosses_faces = false;
        contacts += counts.touching;
        sliding += counts.sliding;
        batch.size = 0;
      };
      // `shifted`: the row has entries across the faces (a periodic row without any takes the
      // walled arithmetic; its image codes are all no_image, whose shift is zero).
      const auto row_pass = [&](int i, auto shifted) {
        constexpr bool with_images = decltype(shifted)::value;
        const Vec3 xi = position[i];
        const double ri = radius[i];
        const int clump_of_row = clump[i];
        for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
          const int j = partner[e];
          Vec3 xj = position[j];
          if constexpr (with_images)
            xj += shift[image[e]];
          const Vec3 d = xj - xi;
          const double reach = equal_radii ? ri + ri : ri + radius[j];
          const double dist2 = d.squaredNorm();
          if (dist2 >= reach * reach) {
            if (may_hold_shear[e]) {
              shear[e] = Vec3::Zero();
              may_hold_shear[e] = 0;
            }
            continue;
          }
          may_hold_shear[e] = 1; // its shear is written below
          if constexpr (with_images)
            batch_crosses_faces = true;
          const int k = batch.size++;
          batch.entry[k] = e;
          batch.i[k] = i;
          batch.j[k] = j;
          batch.a[k] = clump_of_row;
          batch.b[k] = clump[j];
          if constexpr (images)
            batch.image[k] = with_images ? image[e] : PeriodicCell::no_image;
          batch.dist2[k] = dist2;
          for (int c = 0; c < 3; ++c)
            batch.d[c][k] = d[c];
          if (batch.size == contact::PairBatch::capacity)
            flush();
        }
      };
      for (int i = first_row; i < last_row; ++i) {
        if constexpr (images) {
          if (crosses[i])
            row_pass(i, std::true_type{});
          else
            row_pass(i, std::false_type{});
        } else {
          row_pass(i, std::false_type{});
        }
      }
      flush();
    };
    constexpr std::true_type yes;
    constexpr std::false_type no;
    // A periodic specimen takes the same shortcuts: without them its pass cost 17 % more than
    // the walled one for a sphere packing (BM_ContactForcesPeriodic/shape:1).
    const auto pass_for = [&](auto periodic) {
      if (list.sphere_packing())
        pair_pass(periodic, yes, yes);
      else if (list.equal_radii())
        pair_pass(periodic, yes, no);
      else
        pair_pass(periodic, no, no);
    };
    if (specimen.cell)
      pass_for(yes);
    else
      pass_for(no);

    add_wall_forces(specimen, list, first_row, last_row, law, shares);
    busy_seconds_[t] += wall_clock_seconds() - start;
    if (team > 1) { // the same branch on every thread
#pragma omp barrier
    }
    for (int from = 0; from <= t; ++from)
      for (const DeferredShare& share : deferred_[from])
        if (share.clump >= first_clump && share.clump < end_clump) {
          force[share.clump] += share.force;
          torque[share.clump] += share.torque;
        }
    if (specimen.cell)
      subtract_positions_times_forces(specimen, first_clump, end_clump, shares.full_cell);
    if (then_own_clumps) { // this thread's clumps are complete; no other thread writes them
      const double resumed = wall_clock_seconds();
      then_own_clumps(first_clump, end_clump);
      busy_seconds_[t] += wall_clock_seconds() - resumed;
    }
  }

  return finish_step(specimen, list, contacts, sliding, measure);
}

template <bool periodic, bool full_cell>
ContactForces::BatchCounts
ContactForces::add_batch_forces(const Specimen& specimen, NeighborList& list,
                                const contact::PairBatch& batch, const contact::PairLaw& law,
                                const ThreadShares& shares) {
  BatchCounts counts;
  for (int k = 0; k < batch.size; ++k) {
    if (batch.touching[k] == 0.0) { // no overlap after all, as sphere_pair_geometry finds
      list.shear[batch.entry[k]] = Vec3::Zero();
      continue;
    }
    ++counts.touching;
    if (batch.large_twist[k] != 0.0) {
      counts.sliding +=
          add_scalar_pair(specimen, list, batch.i[k], batch.j[k], batch.entry[k], law, shares);
      continue;
    }
    const int a = batch.a[k], b = batch.b[k];
    list.shear[batch.entry[k]] = Vec3(batch.shear[0][k], batch.shear[1][k], batch.shear[2][k]);
    const Vec3 f(batch.force[0][k], batch.force[1][k], batch.force[2][k]);
    shares.add(a, f, Vec3(batch.torque_a[0][k], batch.torque_a[1][k], batch.torque_a[2][k]));
    shares.add(b, -f, -Vec3(batch.torque_b[0][k], batch.torque_b[1][k], batch.torque_b[2][k]));
    counts.sliding += batch.sliding[k] != 0.0;
    shares.add_magnitude(a, f);
    if constexpr (periodic) {
      if (batch.image[k] != PeriodicCell::no_image)
        shares.add_crossing(a, image_shift_[batch.image[k]], f);
      if constexpr (full_cell)
        shares.add_cell_stiffness(a, Vec3(batch.cell_stiffness[0][k], batch.cell_stiffness[1][k],
                                          batch.cell_stiffness[2][k]));
    }
  }
  return counts;
}

void ContactForces::subtract_positions_times_forces(const Specimen& specimen, int first_clump,
                                                    int end_clump, bool full) {
  const Vec3* __restrict position = specimen.clumps.position.data();
  const Vec3* __restrict force = specimen.clumps.force.data();
  const double* __restrict mass = specimen.clumps.mass.data();
  const Vec3 origin = specimen.cell->origin, gravity = specimen.gravity;
  // In a cell a clump's force is its pairs' and gravity's.
  const auto arm_and_force = [&](int k) {
    return std::pair<Vec3, Vec3>{position[k] - origin, force[k] - mass[k] * gravity};
  };
  double *__restrict xx = cell_sums_[0].data(), *__restrict yy = cell_sums_[1].data(),
                     *__restrict zz = cell_sums_[2].data();
  for (int k = first_clump; k < end_clump; ++k) {
    const auto [x, f] = arm_and_force(k);
    xx[k] -= x[0] * f[0];
    yy[k] -= x[1] * f[1];
    zz[k] -= x[2] * f[2];
  }
  if (!full)
    return;
  double *__restrict xy = cell_sums_[3].data(), *__restrict yz = cell_sums_[4].data(),
                     *__restrict zx = cell_sums_[5].data();
  for (int k = first_clump; k < end_clump; ++k) {
    const auto [x, f] = arm_and_force(k);
    xy[k] -= 0.5 * (x[0] * f[1] + x[1] * f[0]);
    yz[k] -= 0.5 * (x[1] * f[2] + x[2] * f[1]);
    zx[k] -= 0.5 * (x[2] * f[0] + x[0] * f[2]);
  }
}

bool ContactForces::add_scalar_pair(const Specimen& specimen, NeighborList& list, int i, int j,
                                    int e, const contact::PairLaw& law,
                                    const ThreadShares& shares) {
  const auto& clumps = specimen.clumps;
  const auto& sph = specimen.spheres;
  const double dt = law.dt;
  // Periodic: j's image x_j + h n, moving at v_b + h_rate n (a rare pair: a branch is cheap).
  const bool periodic = specimen.cell.has_value();
  const int code = periodic ? list.image[e] : PeriodicCell::no_image;
  const auto g = periodic ? contact::sphere_pair_geometry(sph, i, j, image_shift_[code])
                          : contact::sphere_pair_geometry(sph, i, j);
  const int a = sph.clump[i], b = sph.clump[j];
  const auto normal = contact::hertz_normal(law.effective_young, g.radius, g.overlap);
  const double kt = contact::mindlin_stiffness(law.effective_shear, normal.contact_radius);
  const Vec3 wa = clumps.angular_velocity[a], wb = clumps.angular_velocity[b];
  Vec3 v_rel = clumps.velocity[a] + wa.cross(g.arm1) - clumps.velocity[b] - wb.cross(g.arm2);
  if (periodic)
    v_rel -= image_velocity_[code];
  const Vec3 du = v_rel * dt;
  const Vec3 du_t = du - du.dot(g.normal) * g.normal;
  const double twist = 0.5 * (wa + wb).dot(g.normal) * dt;
  const auto shear = contact::mindlin_update(contact::carry_shear(list.shear[e], g.normal, twist),
                                             du_t, kt, law.friction, normal.force);
  list.shear[e] = shear.force;
  const Vec3 f = shear.force - normal.force * g.normal; // on clump a
  shares.add(a, f, g.arm1.cross(f));
  shares.add(b, -f, -g.arm2.cross(f));
  shares.add_magnitude(a, f);
  if (periodic) { // as add_batch_forces
    if (code != PeriodicCell::no_image)
      shares.add_crossing(a, image_shift_[code], f);
    if (shares.full_cell) {
      const Vec3 l = g.arm1 - g.arm2;
      shares.add_cell_stiffness(a, normal.stiffness * g.normal.cwiseProduct(l).cwiseAbs2());
    }
  }
  return shear.sliding;
}

void ContactForces::add_wall_forces(const Specimen& specimen, NeighborList& list, int first_row,
                                    int last_row, const contact::PairLaw& law,
                                    const ThreadShares& shares) {
  const auto& clumps = specimen.clumps;
  const auto& sph = specimen.spheres;
  const double mu_wall = specimen.material.wall_friction, dt = law.dt;
  for_each_wall_pair(list, first_row, last_row, [&](int i, int w, int e) {
    const Wall& wall = specimen.box.walls[w];
    const auto g = contact::sphere_wall_geometry(sph, i, wall);
    if (!g.touching()) {
      walls_[e] = {};
      list.wall_shear[e] = Vec3::Zero();
      return;
    }
    const int a = sph.clump[i];
    const auto normal = contact::hertz_normal(law.effective_young, g.radius, g.overlap);
    Vec3 shear = Vec3::Zero();
    if (mu_wall > 0.0) {
      const double kt = contact::mindlin_stiffness(law.effective_shear, normal.contact_radius);
      const Vec3 wa = clumps.angular_velocity[a];
      Vec3 v_rel = clumps.velocity[a] + wa.cross(g.arm1);
      v_rel[wall.axis] -= wall.velocity;
      const Vec3 du = v_rel * dt;
      const Vec3 du_t = du - du.dot(g.normal) * g.normal;
      const double twist = wa.dot(g.normal) * dt;
      const auto upd =
          contact::mindlin_update(contact::carry_shear(list.wall_shear[e], g.normal, twist), du_t,
                                  kt, mu_wall, normal.force);
      shear = upd.force;
    }
    list.wall_shear[e] = shear;
    const Vec3 f = shear - normal.force * g.normal;
    shares.add(a, f, g.arm1.cross(f));
    shares.add_magnitude(a, f);
    walls_[e] = {normal.force, normal.stiffness, true};
  });
}

int ContactForces::reset_owned_clumps(Specimen& specimen, const NeighborList& list, int first_row,
                                      int first_clump, int end_clump, bool measure) {
  auto& clumps = specimen.clumps;
  // Below direct_from some clump is touched by an earlier row; deferring all of them (one
  // compare per share, no lookup) keeps each one's order just the same.
  int direct_from = first_clump;
  for (int c = first_clump; c < end_clump; ++c) {
    clumps.force[c] = clumps.mass[c] * specimen.gravity;
    clumps.torque[c].setZero();
    if (measure)
      clump_force_sum_[c] = 0.0;
    if (list.first_touching_row(c) < first_row)
      direct_from = c + 1;
  }
  if (specimen.cell) // the terms this step sums
    for (int t = 0, terms = full_cell_step(specimen, measure) ? cell_terms : 3; t < terms; ++t)
      std::fill(cell_sums_[t].begin() + first_clump, cell_sums_[t].begin() + end_clump, 0.0);
  return direct_from;
}

ForceStats ContactForces::finish_step(Specimen& specimen, NeighborList& list, int contacts,
                                      int sliding, bool measure) {
  const int threads = thread_count();
  // The walls and the sums of the magnitudes, in entry and clump order.
  ForceStats stats;
  for (Wall& wall : specimen.box.walls) {
    wall.force = wall.stiffness = 0.0;
    wall.contacts = 0;
  }
  for (std::size_t e = 0; e < walls_.size(); ++e)
    if (walls_[e].touching) {
      Wall& wall = specimen.box.walls[list.wall_index[e]];
      wall.force += walls_[e].normal_force;
      wall.stiffness += walls_[e].stiffness;
      ++wall.contacts;
      ++stats.wall_contacts;
    }
  stats.contacts = contacts;
  stats.sliding = sliding;
  stats.measured = measure;
  if (measure)
    for (double m : clump_force_sum_)
      stats.contact_force_sum += m;
  if (specimen.cell)
    measure_cell(specimen, full_cell_step(specimen, measure));
  // Every so many steps the rows are split again by the threads' measured speeds.
  if (threads > 1 && ++timed_calls_ == rebalance_interval) {
    list.rebalance(busy_seconds_);
    std::fill(busy_seconds_.begin(), busy_seconds_.end(), 0.0);
    timed_calls_ = 0;
  }
  return stats;
}

void ContactForces::measure_cell(Specimen& specimen, bool full) const {
  PeriodicCell& cell = *specimen.cell;
  const auto& c = specimen.clumps;
  const int terms = full ? cell_terms : 3;
  // In an order fixed by the clump numbers alone (each term in SIMD lanes over the clumps), so
  // that the servo sees the same bits on any thread count and split.
  CellSums sum{};
  const int n = static_cast<int>(c.size());
  for (int t = 0; t < terms; ++t) {
    const double* __restrict term = cell_sums_[t].data();
    double total = 0.0;
#pragma omp simd reduction(+ : total)
    for (int k = 0; k < n; ++k)
      total += term[k];
    sum[t] = total;
  }
  const double volume = cell.volume();
  if (full) {
    // The dynamic term, of the velocities relative to the cell's flow.
    const Mat3 flow = cell.velocity_gradient();
    Mat3 kinetic = Mat3::Zero();
    for (std::size_t k = 0; k < c.size(); ++k) {
      const Vec3 v = c.velocity[k] - flow * (c.position[k] - cell.origin);
      kinetic += c.mass[k] * v * v.transpose();
    }
    cell.dynamic_stress = kinetic / volume;
    Mat3 moment;
    moment << sum[0], sum[3], sum[5], sum[3], sum[1], sum[4], sum[5], sum[4], sum[2];
    // Compressive positive: a contact pushes body 1 away from its partner, against the branch.
    cell.stress = cell.dynamic_stress - moment / volume;
    cell.stiffness = Vec3(sum[6], sum[7], sum[8]) / volume;
    return;
  }
  for (int a = 0; a < 3; ++a)
    cell.stress(a, a) = cell.dynamic_stress(a, a) - sum[a] / volume;
}

} // namespace g0lab
