#pragma once
/// What every scenario key, metric and trajectory column means: a short label, a
/// symbol, the unit and a one-line meaning. One table per list, in the order of
/// for_each_field, for_each_metric and trajectory_columns (tests keep them equal),
/// read by `supercav keys`, the comments of a written scenario.toml, the exports
/// and the Python figures' axis labels.

#include <algorithm>
#include <array>
#include <span>
#include <string_view>

namespace supercav {

/// Description of one named quantity.
struct Quantity {
  std::string_view name;     ///< the dotted key, metric or column name
  std::string_view label;    ///< short words for an axis, e.g. "actuator bandwidth"
  std::string_view symbol;   ///< matplotlib mathtext without the dollars, e.g. "\omega_a"; may be empty
  std::string_view unit;     ///< SI unit as text ("rad/s", "m/s^2"); "1" dimensionless, "-" not a quantity
  std::string_view meaning;  ///< one line for `supercav keys`
};

/// Every scenario key, in the order of for_each_field.
inline constexpr std::array<Quantity, 61> scenario_key_quantities = {{
    {"vehicle.g", "gravity", "g", "m/s^2", "gravitational acceleration"},
    {"vehicle.m", "density ratio", "m", "1", "vehicle density / water density"},
    {"vehicle.n", "fin effectiveness", "n", "1", "fin lift effectiveness relative to the cavitator"},
    {"vehicle.Cx0", "cavitator lift coefficient", "C_{x0}", "1", "cavitator lift coefficient at sigma = 0"},
    {"vehicle.sigma", "cavitation number", "\\sigma", "1", "cavitation number of the flow"},
    {"vehicle.Rn", "cavitator radius", "R_n", "m", "radius of the cavitator disc at the nose"},
    {"vehicle.R", "body radius", "R", "m", "radius of the cylindrical afterbody"},
    {"vehicle.L", "body length", "L", "m", "length from cavitator to transom"},
    {"vehicle.V", "forward speed", "V", "m/s", "constant forward speed"},
    {"vehicle.rho", "water density", "\\rho", "kg/m^3", "water density (converts forces to newtons only)"},
    {"cavity.Rc", "transom cavity radius", "R_c", "m",
     "cavity radius at the transom; unset: from the Logvinovich profile"},
    {"cavity.noise.amplitude", "wall-noise amplitude", "A_n", "1",
     "relative gap variation: 0.1 keeps the gap within 90-110 %"},
    {"cavity.noise.bandwidth", "wall-noise bandwidth", "\\omega_n", "rad/s",
     "corner frequency of the wall-noise filter (rad/s, not Hz)"},
    {"cavity.noise.seed", "noise seed", "", "-", "seed of the wall-noise draws"},
    {"actuator.bandwidth", "actuator bandwidth", "\\omega_a", "rad/s",
     "bandwidth of the first-order fin and cavitator lags (rad/s, not Hz: 200 rad/s is 32 Hz)"},
    {"actuator.max_deflection", "deflection limit", "\\delta_{max}", "rad",
     "deflections are held within +-this, both channels (radians, not degrees); unset: no limit"},
    {"actuator.max_rate", "deflection rate limit", "\\dot\\delta_{max}", "rad/s",
     "deflection rates are held within +-this, both channels; unset: no limit"},
    {"actuator.fin.bandwidth", "fin bandwidth", "\\omega_{a,f}", "rad/s",
     "fin actuator bandwidth; unset: actuator.bandwidth"},
    {"actuator.fin.max_deflection", "fin deflection limit", "\\delta_{f,max}", "rad",
     "fin deflection limit (radians); unset: actuator.max_deflection"},
    {"actuator.fin.max_rate", "fin rate limit", "\\dot\\delta_{f,max}", "rad/s",
     "fin deflection rate limit; unset: actuator.max_rate"},
    {"actuator.cavitator.bandwidth", "cavitator bandwidth", "\\omega_{a,c}", "rad/s",
     "cavitator actuator bandwidth; unset: actuator.bandwidth"},
    {"actuator.cavitator.max_deflection", "cavitator deflection limit", "\\delta_{c,max}", "rad",
     "cavitator deflection limit (radians); unset: actuator.max_deflection"},
    {"actuator.cavitator.max_rate", "cavitator rate limit", "\\dot\\delta_{c,max}", "rad/s",
     "cavitator deflection rate limit; unset: actuator.max_rate"},
    {"controller.type", "controller", "", "-",
     "which controller flies the vehicle; feedback_linearizing is the paper's"},
    {"controller.delay_error", "delay error", "\\epsilon_\\tau", "1",
     "relative error of the controller's delay: it assumes tau (1 + delay_error)"},
    {"controller.sample_time", "controller sample time", "T_s", "s",
     "the controller runs every this, a multiple of simulation.dt; unset: dt"},
    {"controller.planing_compensation", "planing compensation", "", "-",
     "the controller cancels its own estimate of the planing force"},
    {"controller.gains.k110", "depth gain k110", "k_{110}", "1/s^2",
     "depth loop s^2 + k111 s + k110 (poles -200 and -200 at the default)"},
    {"controller.gains.k111", "depth gain k111", "k_{111}", "1/s", "depth loop s^2 + k111 s + k110"},
    {"controller.gains.k220", "pitch gain k220", "k_{220}", "1/s^2",
     "pitch loop s^2 + k221 s + k220 (poles -300 and -300 at the default)"},
    {"controller.gains.k221", "pitch gain k221", "k_{221}", "1/s", "pitch loop s^2 + k221 s + k220"},
    {"controller.receding_horizon.horizon", "prediction horizon", "T_h", "s",
     "receding_horizon: length of the predicted future (docs/control.md)"},
    {"controller.receding_horizon.prediction_step", "prediction step", "h", "s",
     "receding_horizon: time step of the prediction, at most the assumed delay"},
    {"controller.receding_horizon.move_steps", "move blocking", "n_b", "1",
     "receding_horizon: prediction steps per free input move"},
    {"controller.receding_horizon.solve_interval", "solve interval", "T_{qp}", "s",
     "receding_horizon: time between optimisations, a multiple of the sample time"},
    {"controller.receding_horizon.depth_weight", "depth weight", "w_z", "1/(m^2 s)",
     "receding_horizon: cost of depth error per second"},
    {"controller.receding_horizon.pitch_weight", "pitch weight", "w_\\theta", "1/(rad^2 s)",
     "receding_horizon: cost of pitch error per second"},
    {"controller.receding_horizon.input_weight", "input weight", "w_u", "1/(rad^2 s)",
     "receding_horizon: cost of deflection away from the reference's feedforward"},
    {"controller.receding_horizon.rate_weight", "rate weight", "w_r", "s/rad^2",
     "receding_horizon: cost of deflection rates"},
    {"controller.receding_horizon.immersion_limit", "immersion limit", "h_{max}", "m",
     "receding_horizon: soft limit on the predicted planing immersion"},
    {"controller.receding_horizon.immersion_weight", "immersion weight", "w_s", "1/m^2",
     "receding_horizon: cost of exceeding the immersion limit"},
    {"maneuver.amplitude", "manoeuvre amplitude", "A", "m", "height of the climb, upwards"},
    {"maneuver.start", "manoeuvre start", "t_1", "s", "time the climb begins"},
    {"maneuver.rise", "rise time", "T_r", "s", "duration of the climb and of the return"},
    {"maneuver.hold", "hold time", "t_h", "s", "time between the end of the climb and the return"},
    {"maneuver.pitch_alignment", "pitch alignment", "\\kappa", "1",
     "pitch reference relative to the path angle (1: the body points along the path)"},
    {"simulation.duration", "duration", "t_f", "s", "simulated time"},
    {"simulation.dt", "time step", "\\Delta t", "s", "RK4 step, at most the cavity delay tau = L/V"},
    {"simulation.max_depth_error", "divergence depth error", "", "m",
     "a run whose |z - z_ref| exceeds this is stopped as diverged (as is one whose |theta| exceeds 1 rad)"},
    {"output.decimate", "decimation", "", "-", "every this-th step goes to the trajectory record"},
    {"validity.max_immersion", "valid immersion", "h_{max}", "m",
     "deepest immersion the planing formula describes; unset: the body radius R"},
    {"validity.max_pitch", "valid pitch", "\\theta_{max}", "rad", "largest |theta| of the small-angle kinematics"},
    {"validity.max_planing_angle", "valid planing angle", "\\alpha_{max}", "rad",
     "largest |alpha| of a planing contact the linear planing force describes"},
    {"validity.max_angle_of_attack", "valid angle of attack", "", "rad",
     "largest fin or cavitator angle of attack the linear lift describes"},
    {"discrete.T", "analysis sample time", "T", "s",
     "sample time of the analysis' discrete system; unset: tau = L/V"},
    {"analysis.bandwidth_from", "bandwidth search, slow end", "", "rad/s",
     "lowest actuator bandwidth the loop analysis' boundary search tries"},
    {"analysis.bandwidth_to", "bandwidth search, fast end", "", "rad/s",
     "highest actuator bandwidth the loop analysis' boundary search tries"},
    {"analysis.sample_time_from", "sample-time search, short end", "", "s",
     "shortest controller sample time the loop analysis' boundary search tries"},
    {"analysis.sample_time_to", "sample-time search, long end", "", "s",
     "longest controller sample time the loop analysis' boundary search tries"},
    {"analysis.planing_immersion", "frozen immersion", "h_0", "m",
     "immersion of the planing contact the planing loop is linearised about; unset: the paper run's deepest point"},
    {"analysis.planing_angle", "frozen planing angle", "\\alpha_0", "rad",
     "planing angle of that contact (positive presses into the wall); unset: at the paper run's deepest point"},
}};

/// Every metric, in the order of for_each_metric.
inline constexpr std::array<Quantity, 21> metric_quantities = {{
    {"diverged", "diverged", "", "-",
     "the run stopped early: a non-finite state, |z - z_ref| > simulation.max_depth_error, |theta| > 1 rad, "
     "or a controller failure"},
    {"diverged_at", "divergence time", "t_{div}", "s", "time of the divergence (diverged runs only)"},
    {"stop_reason", "stop reason", "", "-", "why the run stopped early; empty when it finished"},
    {"valid", "valid", "", "-", "the run stayed inside the validity envelope ([validity]) at every step"},
    {"invalid_at", "invalidity time", "t_{inv}", "s", "first time outside the validity envelope (invalid runs only)"},
    {"invalid_reason", "invalidity reason", "", "-", "the check that failed first; empty for a valid run"},
    {"simulated_time", "simulated time", "t_{end}", "s", "time the run reached"},
    {"rms_z_error", "rms tracking error", "\\mathrm{rms}(z - z_{ref})", "m", "root mean square of z - z_ref"},
    {"max_abs_z_error", "max tracking error", "\\max|z - z_{ref}|", "m", "largest |z - z_ref|"},
    {"max_abs_theta_error", "max pitch error", "\\max|\\theta - \\theta_{ref}|", "rad", "largest |theta - theta_ref|"},
    {"max_immersion", "max immersion", "\\max h", "m", "deepest immersion of the transom into the cavity wall"},
    {"planing_fraction", "planing share", "", "1", "share of steps planing on either wall"},
    {"top_planing_fraction", "top-planing share", "", "1", "share of steps planing on the upper wall"},
    {"planing_episodes", "planing episodes", "", "-", "entries from free flight into planing"},
    {"max_abs_planing_force", "max planing force", "\\max|F_p|", "N", "largest |planing force|"},
    {"max_abs_delta_f", "max fin deflection", "\\max|\\delta_f|", "rad", "largest |fin deflection|"},
    {"max_abs_delta_c", "max cavitator deflection", "\\max|\\delta_c|", "rad", "largest |cavitator deflection|"},
    {"max_abs_delta_f_rate", "max fin rate", "\\max|\\dot\\delta_f|", "rad/s", "largest |fin deflection rate|"},
    {"max_abs_delta_c_rate", "max cavitator rate", "\\max|\\dot\\delta_c|", "rad/s",
     "largest |cavitator deflection rate|"},
    {"clamped_fraction", "clamped share", "", "1",
     "share of controller samples whose command the actuator limits had to clip"},
    {"max_abs_q", "max pitch rate", "\\max|q|", "rad/s", "largest |pitch rate|"},
}};

/// Every trajectory column, in the order of trajectory_columns.
inline constexpr std::array<Quantity, 16> trajectory_quantities = {{
    {"t", "time", "t", "s", "time"},
    {"z", "depth", "z", "m", "nose depth, positive down"},
    {"theta", "pitch", "\\theta", "rad", "pitch angle, positive nose up"},
    {"w", "vertical velocity", "w", "m/s", "body-axis vertical velocity, positive down"},
    {"q", "pitch rate", "q", "rad/s", "pitch rate"},
    {"delta_f", "fin deflection", "\\delta_f", "rad", "fin deflection"},
    {"delta_c", "cavitator deflection", "\\delta_c", "rad", "cavitator deflection"},
    {"delta_f_cmd", "commanded fin deflection", "\\delta_{f,cmd}", "rad", "fin deflection commanded"},
    {"delta_c_cmd", "commanded cavitator deflection", "\\delta_{c,cmd}", "rad", "cavitator deflection commanded"},
    {"z_ref", "reference depth", "z_{ref}", "m", "reference depth"},
    {"theta_ref", "reference pitch", "\\theta_{ref}", "rad", "reference pitch"},
    {"mode", "flight mode", "", "-", "0 free flight, 1 bottom planing, 2 top planing"},
    {"immersion", "immersion", "h", "m", "immersion of the transom into the cavity wall (0 in free flight)"},
    {"offset", "transom offset", "e", "m", "transom offset from the cavity centre"},
    {"gap", "wall gap", "\\Delta", "m", "gap between body and cavity wall at the transom, with noise"},
    {"planing_force", "planing force", "F_p", "N", "planing force, positive down"},
}};

/// The entry named `name` in `table`, or nullptr.
constexpr const Quantity* find_quantity(std::span<const Quantity> table, std::string_view name) {
  const auto it = std::find_if(table.begin(), table.end(), [&](const Quantity& q) { return q.name == name; });
  return it == table.end() ? nullptr : &*it;
}

}  // namespace supercav
