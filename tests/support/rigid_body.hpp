#pragma once
// A free rigid body (the hexarotor's mass and inertia) under gravity and a body wrench,
// integrated by its own Runge-Kutta scheme on SE(3) × R⁶: the tests' independent plant.
#include "vbic/geometry/se3.hpp"

#include <Eigen/Core>

namespace vbic::testing {

struct RigidBody {
  double m = 2.5;
  Eigen::Matrix3d J = Eigen::Vector3d(0.051, 0.050, 0.094).asDiagonal();
  double g = 9.81;

  // Newton-Euler in the body frame, CoM at B's origin, gravity along −z of W.
  [[nodiscard]] geometry::Twistd acceleration(const geometry::Posed& X_WB, const geometry::Twistd& V,
                                              const geometry::Wrenchd& W_B) const {
    const Eigen::Vector3d w = V.head<3>(), v = V.tail<3>();
    const Eigen::Vector3d f_g = X_WB.linear().transpose() * Eigen::Vector3d(0, 0, -m * g);
    geometry::Twistd a;
    a.head<3>() = J.inverse() * (W_B.head<3>() - w.cross(J * w));
    a.tail<3>() = (W_B.tail<3>() + f_g) / m - w.cross(v);
    return a;
  }
  [[nodiscard]] double kinetic(const geometry::Twistd& V) const {
    return 0.5 * V.head<3>().dot(J * V.head<3>()) + 0.5 * m * V.tail<3>().squaredNorm();
  }

  // One RK4 step of length dt; wrench(t, X_WB, V_B) gives the body wrench (poses advanced by
  // exponentials of the body twist).
  template <typename WrenchFn>
  void rk4(double t, double dt, geometry::Posed& X, geometry::Twistd& V, const WrenchFn& wrench) const {
    using geometry::Twistd;
    const auto f = [&](double ts, const geometry::Posed& Xs, const Twistd& Vs) {
      return acceleration(Xs, Vs, wrench(ts, Xs, Vs));
    };
    const Twistd k1 = f(t, X, V);
    const Twistd V2 = V + 0.5 * dt * k1;
    const geometry::Posed X2 = X * geometry::exp_se3(Twistd(0.5 * dt * V));
    const Twistd k2 = f(t + 0.5 * dt, X2, V2);
    const Twistd V3 = V + 0.5 * dt * k2;
    const geometry::Posed X3 = X * geometry::exp_se3(Twistd(0.5 * dt * V2));
    const Twistd k3 = f(t + 0.5 * dt, X3, V3);
    const Twistd V4 = V + dt * k3;
    const geometry::Posed X4 = X * geometry::exp_se3(Twistd(dt * V3));
    const Twistd k4 = f(t + dt, X4, V4);
    X = X * geometry::exp_se3(Twistd(dt / 6.0 * (V + 2 * V2 + 2 * V3 + V4)));
    V = V + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
};

}  // namespace vbic::testing
