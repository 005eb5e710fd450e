#pragma once
// uuvmpc: every public header of the library, for programs that use it as a package:
//   find_package(uuvmpc CONFIG REQUIRED)  +  target_link_libraries(app PRIVATE uuvmpc::uuvmpc)
//   #include <uuvmpc/uuvmpc.hpp>
//
// A plain list, by layer from the bottom up: when a header is added to, moved between or removed
// from the layers (src/uuvmpc/<layer>/, everything but app/), edit this list too. The test
// install.umbrella_header checks that it names every header of every layer, and the installed
// examples (examples/, test install.find_package_examples) compile it.

// core: the settings description (key, range, unit), SettingError
#include "uuvmpc/core/settings.hpp"

// model: vehicle parameters, dynamics, kinematics, quasi-LPV form, ZOH
#include "uuvmpc/model/types.hpp"
#include "uuvmpc/model/thrusters.hpp"
#include "uuvmpc/model/vehicle.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/zoh.hpp"
#include "uuvmpc/model/zoh_integrating.hpp"
#include "uuvmpc/model/sensors.hpp"
#include "uuvmpc/model/measurement.hpp"
#include "uuvmpc/model/six_dof.hpp"

// qp: QP interface, Hildreth's procedure, dual active-set solver, QP text format
#include "uuvmpc/qp/qp_types.hpp"
#include "uuvmpc/qp/cholesky_factor.hpp"
#include "uuvmpc/qp/validation.hpp"
#include "uuvmpc/qp/row_equilibration.hpp"
#include "uuvmpc/qp/prepared_rows.hpp"
#include "uuvmpc/qp/qp_solver.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/qp_problem.hpp"
#include "uuvmpc/qp/result_fields.hpp"

// analysis: step-response metrics, signal statistics, limit cycles
#include "uuvmpc/analysis/checks.hpp"
#include "uuvmpc/analysis/signal_stats.hpp"
#include "uuvmpc/analysis/step_metrics.hpp"
#include "uuvmpc/analysis/limit_cycle.hpp"
#include "uuvmpc/analysis/disturbance_metrics.hpp"

// sim: the plant, the thruster-level actuation
#include "uuvmpc/sim/free_surface.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/sim/thruster_plant.hpp"
#include "uuvmpc/sim/sensor_fault.hpp"
#include "uuvmpc/sim/sensor_simulator.hpp"

// control: controller interface, MPC, estimator, DARE, PID, fuzzy PID, LQR, vehicle-derived defaults
#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/riccati.hpp"
#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/control/linear_loop.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/mpc_prediction.hpp"
#include "uuvmpc/control/mpc_qp.hpp"
#include "uuvmpc/control/mpc_rti.hpp"
#include "uuvmpc/control/mpc_settings.hpp"
#include "uuvmpc/control/mpc_solve.hpp"
#include "uuvmpc/control/mpc_supervisor.hpp"
#include "uuvmpc/control/thruster_mpc.hpp"
#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/thrust_allocation.hpp"
#include "uuvmpc/control/attainable_set.hpp"

// study: references and LOS guidance, the closed loop, scenarios, controller factory, experiments, the paper, the QP study, campaigns
#include "uuvmpc/study/reference.hpp"
#include "uuvmpc/study/guidance.hpp"
#include "uuvmpc/study/actuation.hpp"
#include "uuvmpc/study/closed_loop.hpp"
#include "uuvmpc/study/scenario.hpp"
#include "uuvmpc/study/controller_factory.hpp"
#include "uuvmpc/study/controller_settings.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/study/paper.hpp"
#include "uuvmpc/study/qp_study.hpp"
#include "uuvmpc/study/campaign.hpp"
#include "uuvmpc/study/review.hpp"

// io: TOML reading, vehicle and scenario files, reports, output files, figures, campaign files and reports
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/csv.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/io/thruster_file.hpp"
#include "uuvmpc/io/attainable_output.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/settings_json.hpp"
#include "uuvmpc/io/paper_report.hpp"
#include "uuvmpc/io/qp_study_report.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/review_report.hpp"
#include "uuvmpc/io/comparison_report.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/plots.hpp"
#include "uuvmpc/io/campaign_file.hpp"
#include "uuvmpc/io/campaign_report.hpp"
#include "uuvmpc/io/qp_file.hpp"
