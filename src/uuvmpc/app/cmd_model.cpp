// `uuvmpc model`: the nonlinear model and its quasi-LPV form (eq. 5) at one state.
#include <memory>
#include <string>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc::app {
namespace {

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(i, k));
    j.push_back(row);
  }
  return j;
}

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

}  // namespace

void add_model_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("model", "Evaluate the nonlinear model and its quasi-LPV form (eq. 5) at a state");
  struct Options {
    std::string vehicle, state, thrust = "0,0,0,0";
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--vehicle", o->vehicle, "vehicle file (TOML)")->required();
  cmd->add_option("--state", o->state, "u,v,w,r,xi,eta,zeta,psi (m/s, rad/s, m, rad)")->required();
  cmd->add_option("--thrust", o->thrust, "Tx,Ty,Tz,Mz (N, N*m)")->capture_default_str();
  cmd->callback([o] {
    const auto xs = parse_numbers(o->state, 8, "--state");
    const Vec4 tau = parse_vec4(o->thrust, "--thrust");
    const VehicleModel model(io::load_vehicle(o->vehicle));
    const Vec8 x = Eigen::Map<const Vec8>(xs.data());
    LpvModel lpv;
    model.lpv(x, lpv);
    nlohmann::json j;
    j["state"] = vector_json(x);
    j["thrust"] = vector_json(tau);
    j["xdot"] = vector_json(model.derivative(x, tau));
    j["A"] = matrix_json(lpv.A);
    j["B"] = matrix_json(lpv.B);
    j["d"] = vector_json(lpv.d);
    j["note"] = "xdot = A x + B thrust + d (quasi-LPV form of eq. 5, exact; d is the net-buoyancy term)";
    fmt::print("{}\n", j.dump(2));
  });
}

}  // namespace uuvmpc::app
