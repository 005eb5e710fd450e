#include "support/vehicles.hpp"

#include <memory>
#include <numbers>
#include <utility>

namespace uuvmpc::test {

namespace {

Thruster thruster(std::string name, const Eigen::Vector3d& position, const Eigen::Vector3d& direction,
                  double max_forward, double max_reverse, double time_constant) {
  Thruster t;
  t.name = std::move(name);
  t.position = position;
  t.direction = direction.normalized();  // as the file reader does (rounded entries such as 0.70711)
  t.max_forward = max_forward;
  t.max_reverse = max_reverse;
  t.time_constant = time_constant;
  return t;
}

/// The per-DOF box [thrusters]: max, min and the lag.
ThrusterLimits limits(const Vec4& max, const Vec4& min, double time_constant) {
  ThrusterLimits l;
  l.max = max;
  l.min = min;
  l.time_constant = time_constant;
  return l;
}

}  // namespace

Vehicle jiaolong() {
  Vehicle v;
  v.name = "HOV Jiao-long (stand-in set)";
  v.rho = 1025.0;
  v.length = 8.2;
  v.height = 3.4;
  v.mass = 22000.0;
  v.Iz = 9.25e4;
  v.net_buoyancy = 0.0;
  v.Ix = 2.5e4;
  v.Iy = 9.55e4;
  v.zG = 0.15;
  v.munk_moment = false;
  HydroCoefficients& h = v.hydro;
  h.Xudot = -6800.0;
  h.Yvdot = -34500.0;
  h.Zwdot = -34500.0;
  h.Nrdot = -66000.0;
  h.Kpdot = -5000.0;
  h.Mqdot = -66000.0;
  h.Xuu = -2110.0;
  h.Yvv = -10300.0;
  h.Zww = -9000.0;
  h.Nrr = -1.77e5;
  h.Kpp = -1.26e4;
  h.Mqq = -1.56e5;
  h.Xu = -211.0;
  h.Yv = -1030.0;
  h.Zw = -900.0;
  h.Nr = -8850.0;
  h.Kp = -630.0;
  h.Mq = -7820.0;
  v.thrusters = limits(Vec4(3490.0, 870.0, 1750.0, 2790.0), Vec4(-3490.0, -870.0, -1750.0, -2790.0), 0.3);
  v.thruster_layout.thrusters = {
      thruster("stern_port_upper", {-3.6, -0.8, -0.5}, {1.0, 0.0, 0.0}, 872.5, 872.5, 0.3),
      thruster("stern_port_lower", {-3.6, -0.8, 0.5}, {1.0, 0.0, 0.0}, 872.5, 872.5, 0.3),
      thruster("stern_stbd_upper", {-3.6, 0.8, -0.5}, {1.0, 0.0, 0.0}, 872.5, 872.5, 0.3),
      thruster("stern_stbd_lower", {-3.6, 0.8, 0.5}, {1.0, 0.0, 0.0}, 872.5, 872.5, 0.3),
      thruster("vertical_port", {0.0, -1.2, 0.0}, {0.0, 0.0, 1.0}, 875.0, 875.0, 0.3),
      thruster("vertical_stbd", {0.0, 1.2, 0.0}, {0.0, 0.0, 1.0}, 875.0, 875.0, 0.3),
      thruster("bow_lateral", {3.2, 0.0, 0.0}, {0.0, 1.0, 0.0}, 870.0, 870.0, 0.3),
  };
  return v;
}

Vehicle bluerov2_heavy() {
  Vehicle v;
  v.name = "BlueROV2 Heavy";
  v.rho = 1000.0;
  v.length = 0.457;
  v.height = 0.254;
  v.mass = 13.5;
  v.Iz = 0.37;
  v.net_buoyancy = 0.0;
  v.munk_moment = false;
  HydroCoefficients& h = v.hydro;
  h.Xudot = -6.36;
  h.Yvdot = -7.12;
  h.Zwdot = -18.69;
  h.Nrdot = -0.2215;
  h.Xuu = -141.0;
  h.Yvv = -217.0;
  h.Zww = -190.0;
  h.Nrr = -1.5;
  h.Xu = -13.7;
  h.Yv = 0.0;
  h.Zw = -33.0;
  h.Nr = 0.0;
  v.thrusters = limits(Vec4(110.0, 110.0, 160.0, 30.0), Vec4(-110.0, -110.0, -160.0, -30.0), 0.1);
  v.thruster_layout.thrusters = {
      thruster("t1_front_stbd", {0.156, 0.111, 0.085}, {0.70711, -0.70711, 0.0}, 51.5, 40.2, 0.1),
      thruster("t2_front_port", {0.156, -0.111, 0.085}, {0.70711, 0.70711, 0.0}, 51.5, 40.2, 0.1),
      thruster("t3_rear_stbd", {-0.156, 0.111, 0.085}, {-0.70711, -0.70711, 0.0}, 51.5, 40.2, 0.1),
      thruster("t4_rear_port", {-0.156, -0.111, 0.085}, {-0.70711, 0.70711, 0.0}, 51.5, 40.2, 0.1),
      thruster("t5_vertical_front_stbd", {0.120, 0.218, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.1),
      thruster("t6_vertical_front_port", {0.120, -0.218, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.1),
      thruster("t7_vertical_rear_stbd", {-0.120, 0.218, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.1),
      thruster("t8_vertical_rear_port", {-0.120, -0.218, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.1),
  };
  return v;
}

Vehicle rexrov() {
  Vehicle v;
  v.name = "RexROV (uuv_simulator)";
  v.rho = 1028.0;
  v.length = 2.6;
  v.height = 1.60;
  v.mass = 1862.87;
  v.Iz = 691.23;
  v.net_buoyancy = 0.0;
  v.munk_moment = false;
  HydroCoefficients& h = v.hydro;
  h.Xudot = -779.8;
  h.Yvdot = -1222.0;
  h.Zwdot = -3660.0;
  h.Nrdot = -224.3;
  h.Xuu = -748.0;
  h.Yvv = -993.0;
  h.Zww = -1821.0;
  h.Nrr = -523.0;
  h.Xu = -74.8;
  h.Yv = -69.5;
  h.Zw = -728.4;
  h.Nr = -105.0;
  v.thrusters = limits(Vec4(5600.0, 5600.0, 8000.0, 3400.0), Vec4(-5600.0, -5600.0, -8000.0, -3400.0), 0.05);
  // Eight thrusters of one kind with a thrust curve (kt, max_rpm).
  auto curved = [](std::string name, const Eigen::Vector3d& position, const Eigen::Vector3d& direction) {
    Thruster t = thruster(std::move(name), position, direction, 2000.0, 2000.0, 0.05);
    t.kt = 3.39953e-6;
    t.max_rpm = 24260.0;
    return t;
  };
  v.thruster_layout.thrusters = {
      curved("thruster_0", {-0.890895, -0.334385, -0.528822}, {0.15974, 0.21361, -0.96377}),
      curved("thruster_1", {-0.890895, 0.334385, -0.528822}, {0.15974, -0.21361, -0.96377}),
      curved("thruster_2", {0.890895, -0.334385, -0.528822}, {-0.15974, 0.21361, -0.96377}),
      curved("thruster_3", {0.890895, 0.334385, -0.528822}, {-0.15974, -0.21361, -0.96377}),
      curved("thruster_4", {-0.412125, -0.505415, -0.129}, {0.70711, -0.70711, 0.0}),
      curved("thruster_5", {-0.412125, 0.505415, -0.129}, {0.70711, 0.70711, 0.0}),
      curved("thruster_6", {0.412125, -0.505415, -0.129}, {-0.70711, -0.70711, 0.0}),
      curved("thruster_7", {0.412125, 0.505415, -0.129}, {-0.70711, 0.70711, 0.0}),
  };
  return v;
}

Vehicle small_rov() {
  Vehicle v;
  v.name = "Small ROV 30 kg (stand-in set)";
  v.rho = 1025.0;
  v.length = 0.70;
  v.height = 0.40;
  v.mass = 30.0;
  v.Iz = 1.13;
  v.net_buoyancy = -3.0;
  v.Ix = 0.67;
  v.Iy = 1.04;
  v.zG = 0.04;
  v.munk_moment = false;
  HydroCoefficients& h = v.hydro;
  h.Xudot = -13.3;
  h.Yvdot = -14.9;
  h.Zwdot = -39.2;
  h.Nrdot = -0.64;
  h.Kpdot = -0.35;
  h.Mqdot = -0.56;
  h.Xuu = -123.0;
  h.Yvv = -172.0;
  h.Zww = -215.0;
  h.Nrr = -4.8;
  h.Kpp = -2.4;
  h.Mqq = -5.3;
  h.Xu = -12.3;
  h.Yv = -17.2;
  h.Zw = -21.5;
  h.Nr = -0.48;
  h.Kp = -0.24;
  h.Mq = -0.53;
  v.thrusters = limits(Vec4(110.0, 110.0, 160.0, 48.0), Vec4(-110.0, -110.0, -200.0, -48.0), 0.15);

  SensorSuite& s = v.sensors;
  s.position.enabled = true;
  s.position.noise_std.setConstant(0.2);
  s.position.outlier_std.setConstant(2.0);
  s.position.timing.rate = 1.0;
  s.position.timing.latency = 1.0;
  s.position.timing.outlier_probability = 0.01;
  s.depth.enabled = true;
  s.depth.noise_std.setConstant(0.01);
  s.depth.timing.rate = 10.0;
  s.heading.enabled = true;
  s.heading.noise_std.setConstant(0.5 * (std::numbers::pi / 180.0));  // 0.5 deg in the file
  s.heading.timing.rate = 10.0;
  s.dvl.enabled = true;
  s.dvl.noise_std.setConstant(0.01);
  s.dvl.timing.rate = 5.0;
  s.dvl.timing.latency = 0.2;
  s.dvl.timing.dropout_probability = 0.02;
  s.gyro.enabled = true;
  s.gyro.noise_std.setConstant(0.001);
  s.gyro.timing.rate = 10.0;

  v.thruster_layout.thrusters = {
      thruster("t1_front_stbd", {0.25, 0.19, 0.10}, {0.70711, -0.70711, 0.0}, 51.5, 40.2, 0.15),
      thruster("t2_front_port", {0.25, -0.19, 0.10}, {0.70711, 0.70711, 0.0}, 51.5, 40.2, 0.15),
      thruster("t3_rear_stbd", {-0.25, 0.19, 0.10}, {-0.70711, -0.70711, 0.0}, 51.5, 40.2, 0.15),
      thruster("t4_rear_port", {-0.25, -0.19, 0.10}, {-0.70711, 0.70711, 0.0}, 51.5, 40.2, 0.15),
      thruster("t5_vertical_front_stbd", {0.22, 0.21, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.15),
      thruster("t6_vertical_front_port", {0.22, -0.21, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.15),
      thruster("t7_vertical_rear_stbd", {-0.22, 0.21, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.15),
      thruster("t8_vertical_rear_port", {-0.22, -0.21, 0.0}, {0.0, 0.0, -1.0}, 51.5, 40.2, 0.15),
  };
  return v;
}

const std::shared_ptr<const VehicleModel>& shared_jiaolong_model() {
  static const std::shared_ptr<const VehicleModel> model = std::make_shared<const VehicleModel>(jiaolong());
  return model;
}

const VehicleModel& jiaolong_model() { return *shared_jiaolong_model(); }

const VehicleModel& small_rov_model() {
  static const VehicleModel model(small_rov());
  return model;
}

Vehicle fully_coupled_jiaolong() {
  Vehicle v = jiaolong();
  HydroCoefficients& h = v.hydro;
  h.Yrdot = h.Nvdot = -3000.0;
  h.Xrr = -500; h.Xvr = 800; h.Xvv = -300; h.Xww = -250;
  h.Yur = 1200; h.Yrr = -900; h.Yuv = -2500; h.Yvw = 150;
  h.Zrr = -100; h.Zvr = 60; h.Zuw = -1800; h.Zuaw = -700; h.Zvv = 40;
  h.Nur = -4000; h.Nuv = -9000; h.Nvv = 300; h.Nvw = -200;
  v.net_buoyancy = 150.0;
  v.munk_moment = true;
  return v;
}

}  // namespace uuvmpc::test
