// Parallel bond between two spheres (Potyondy & Cundall 2004, Int. J. Rock Mech. Min.
// Sci. 41, "A bonded-particle model for rock", sec. 2.2; PFC3D's parallel bond).
//
// A bond of radius R (absolute, or lambda * min(r_i, r_j)), area A = pi R^2, moments
// I = pi R^4 / 4, J = pi R^4 / 2, normal and shear stiffnesses kn, ks in stress per
// displacement [Pa/m], acts at the contact point c alongside the contact law. Its
// force and moment on sphere i are built incrementally from the relative motion of j:
//   dFn = kn A du_n,  dFs = ks A du_s,  dMt = ks J dtheta_n,  dMb = kn I dtheta_s,
// du = (v_j,c - v_i,c) dt (contact-point velocities), dtheta = (w_j - w_i) dt, split
// into the normal (n, from i to j) and tangential parts; du_n is the change of the
// centres' distance since the last update, |d| - |d_prev|, exact: v . n dt with one
// normal misstates each step's lengthening by |du_s|^2 / (2 L) (n at the step's end
// overstates it), a ratchet under transverse vibration (a paper-size bonded grid's ribs
// crept 1.5 % shorter, their bonds in tension, over ~1.5 M steps). Fn > 0 is tension: the force on
// i is Fn n + Fs (j gets minus it), the moment on i Mt n + Mb; the stored tangential
// vectors are turned into the current tangent plane each step (magnitude kept).
// The bond breaks when  sigma_max = Fn/A + |Mb| R / I >= sigma_c  (tension positive)
// or  tau_max = |Fs|/A + |Mt| R / J >= tau_c;  it then carries nothing for ever.
// Optional stiffness-proportional damping (a Kelvin-Voigt dashpot beside each spring,
// the bonded counterpart of the FE grid's Rayleigh beta, explicit_dynamics.hpp): a
// viscous force and moment beta times the rate of the elastic ones,
//   Fv = beta (kn A v_n n + ks A v_s),  Mv = beta (ks J w_n n + kn I w_s),
// applied with them but not stored and not counted for breakage; a mode of angular
// frequency omega gets the damping ratio beta omega / 2 (a free bonded pair: the
// amplitude falls as exp(-beta omega^2 t / 2); test). Its explicit stable step is
// (2 / omega) (sqrt(1 + zeta^2) - zeta), below the undamped 2 / omega.
#pragma once
#include "types.hpp"

namespace bg::dem {

struct ParallelBondParameters {
  double radius = 0.0;            ///< absolute bond radius [m]; <= 0: use the multiplier
  double radius_multiplier = 1.0; ///< lambda: R = lambda * min(r_i, r_j) [-]
  double kn = 0.0;                ///< normal stiffness [Pa/m]
  double ks = 0.0;                ///< shear stiffness [Pa/m]
  double tensile_strength = 1e300;  ///< sigma_c [Pa]
  double shear_strength = 1e300;    ///< tau_c [Pa]
  double damping = 0.0;             ///< stiffness-proportional damping beta [s]; 0: none
};

/// The state of one bond (kept in checkpoints).
struct BondState {
  int i = -1, j = -1;   ///< spheres
  int type = 0;         ///< index of its parameter set
  double radius = 0.0;  ///< R [m]
  double fn = 0.0;      ///< normal force, tension positive [N]
  Vec3 fs = Vec3::Zero();  ///< shear force on i [N]
  double mt = 0.0;      ///< twisting moment on i about n [N m]
  Vec3 mb = Vec3::Zero();  ///< bending moment on i [N m]
  bool broken = false;
  long broke_at_step = -1;  ///< the step in which it broke
  double length = 0.0;  ///< centre distance at its last update [m]; 0: not known (the next update takes v . n dt)
};

struct BondGeometry {
  double area, inertia, polar;  ///< A, I, J
};
BondGeometry bond_geometry(double radius);

/// Bond radius for spheres of radii ri, rj.
double bond_radius(const ParallelBondParameters& p, double ri, double rj);

/// Advances the bond over dt: n the current unit normal (i to j), `length` the current
/// centre distance, dv the velocity of j's contact point relative to i's, dw = w_j - w_i.
/// Returns true when it broke now (never with `can_break` false: the bond then stays
/// elastic beyond its strength).
bool update_bond(const ParallelBondParameters& p, BondState& b, const Vec3& n, double length, const Vec3& dv,
                 const Vec3& dw, double dt, bool can_break = true);

/// The bond's viscous force and moment on i (stiffness-proportional damping, p.damping)
/// for the relative motion dv, dw of j (as update_bond's), n the current normal; zero
/// for a broken bond or without damping.
void bond_damping(const ParallelBondParameters& p, const BondState& b, const Vec3& n, const Vec3& dv, const Vec3& dw,
                  Vec3& force, Vec3& moment);

/// The bond's loads after its spheres, of radii ri, rj, have moved rigidly from where the
/// bond was made unloaded (centres x0i, x0j) to xi, xj, each turned by Ri, Rj: the integral
/// of update_bond's increments along a path on which the spheres' relative rotation stays
/// small (a bonded grid put into the deformed shape of another model of the same grid,
/// coupling/fe_grid_shape.hpp). With n the current normal, c0 = x0i + ai n0 the contact
/// point when made (ai = ri - overlap / 2, as update_bond's) and theta the relative rotation
/// vector of j, log(Rj Ri^T) turned back by half of Ri (the sum of the increments of steady
/// spins, to second order):
///   Fn = kn A (|xj - xi| - |x0j - x0i|),
///   u  = (xj + Rj (c0 - x0j)) - (xi + Ri (c0 - x0i)),   Fs = ks A (u - (u . n) n),
///   Mt = ks J theta . n,   Mb = kn I (theta - (theta . n) n);
/// `length` becomes the current distance. Exact for Fn and for any rigid motion of the
/// pair (no load); the moments are the increments of steady spins summed, to second order
/// in the rotations; Fs carries the material contact point, where the increments carry the
/// arm along the current normal: apart by ~a |phi|^2 / 2 for a ball turned by phi (test:
/// the increments summed along a path). A broken bond is left as it is.
void load_bond_by_motion(const ParallelBondParameters& p, BondState& b, const Vec3& x0i, const Vec3& x0j, double ri,
                         double rj, const Vec3& xi, const Vec3& xj, const Mat3& Ri, const Mat3& Rj);

/// Largest normal and shear stress of the bond [Pa] (the breakage measures).
void bond_stresses(const BondState& b, double& sigma_max, double& tau_max);

}  // namespace bg::dem
