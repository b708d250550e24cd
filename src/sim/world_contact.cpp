// The tool's contact with the targets: the deepest of the tip's contacts, with its friction
// along the slip it would have without friction.
#include "world_impl.hpp"

#include <Eigen/Cholesky>

namespace vbic::sim {

using namespace detail;

// Tangential velocity of the tool's point at p_W relative to the target at the end of this
// step if there were no contact: now plus h times the point's acceleration under the forces
// accumulated so far and gravity (rigid-body kinematics, gyroscopic term included).
Eigen::Vector3d World::Impl::predicted_slip(const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W,
                                            dBodyID target_body) const {
  const Eigen::Matrix3d R_WB = rotation_of(body);
  const Eigen::Vector3d w_W = to_eigen(dBodyGetAngularVel(body));
  const Eigen::Vector3d r_W = p_W - to_eigen(dBodyGetPosition(body));
  const Eigen::Matrix3d J_W = R_WB * inertia_B * R_WB.transpose();
  const Eigen::Vector3d a_com =
      to_eigen(dBodyGetForce(body)) / mass_kg - Eigen::Vector3d(0, 0, params.gravity_mps2);
  const Eigen::Vector3d alpha_W = J_W.ldlt().solve(to_eigen(dBodyGetTorque(body)) - w_W.cross(J_W * w_W));
  const Eigen::Vector3d a_point = a_com + alpha_W.cross(r_W) + w_W.cross(w_W.cross(r_W));
  const Eigen::Vector3d v_rel =
      velocity_of_point(body, p_W) + params.step_s * a_point - velocity_of_point(target_body, p_W);
  return v_rel - v_rel.dot(n_W) * n_W;
}

void World::Impl::make_contact() {
  contact = ContactReading{};
  dContactGeom deepest{};
  int deepest_target = -1;
  constexpr int kMaxContacts = 16;
  dContactGeom found[kMaxContacts];
  for (std::size_t i = 0; i < targets.size(); ++i) {
    // The front first, so that it wins a tie: a tip in front of a surface is pushed out to the
    // front. From behind only the back mesh finds the tip (ODE skips triangles it is behind),
    // and in front the back mesh's contacts (triangles near a crease the centre is behind) are
    // no deeper than the front's, since the front triangle under the tip is the nearest.
    for (dGeomID geom : {targets[i].geom, targets[i].back_geom}) {
      if (!geom) continue;
      const int n = dCollide(tip, geom, kMaxContacts, found, sizeof(dContactGeom));
      for (int k = 0; k < n; ++k) {
        if (deepest_target < 0 || found[k].depth > deepest.depth) {
          deepest = found[k];
          deepest_target = static_cast<int>(i);
        }
      }
    }
  }
  if (deepest_target < 0) return;
  dBodyID target_body = targets[static_cast<std::size_t>(deepest_target)].body;
  const Eigen::Vector3d p_W = to_eigen(deepest.pos);
  const Eigen::Vector3d n_W = to_eigen(deepest.normal);
  const Eigen::Vector3d v_slip = predicted_slip(p_W, n_W, target_body);

  dContact c{};
  c.geom = deepest;
  c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
  c.surface.mu = params.contact.friction_coefficient;
  c.surface.soft_erp = softness.erp;
  c.surface.soft_cfm = softness.cfm;
  // ODE's friction is a pyramid; with its first axis against the slip the tool would have
  // without friction, the bound is μ N along the slip whatever its direction (a cone-like law),
  // and a stuck tool starts to slide in the direction it is pushed.
  if (v_slip.norm() > 1e-12) {
    const Eigen::Vector3d dir = -v_slip.normalized();
    c.surface.mode |= dContactFDir1;
    c.fdir1[0] = dir.x();
    c.fdir1[1] = dir.y();
    c.fdir1[2] = dir.z();
  }
  dJointID joint = dJointCreateContact(world, contact_joints, &c);
  dJointAttach(joint, body, target_body);
  dJointSetFeedback(joint, &feedback);
  contact.in_contact = true;
  contact.target = deepest_target;
  contact.p_W = p_W;
  contact.n_W = n_W;
  contact.penetration_m = deepest.depth;
}

}  // namespace vbic::sim
