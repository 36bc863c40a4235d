#pragma once
// `lhmp view`: one self-contained HTML page to look at a map of dynamics through the day
// (docs/viz.md, "Interactive view"). The page carries its scripts (Leaflet, read from the Debian
// package libjs-leaflet when the page is written, and the page's own code), its styles and its
// data; it needs no server and no network.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"

namespace lhmp::viz {

struct ViewOptions {
  /// Hours added to the data's time to show local clock times on the slider. Unset: the map's own
  /// (a NeMo day-mode model's utc_offset_s, an hour-of-day sequence's offset), else 0 (UTC).
  std::optional<double> utc_offset_h;
  /// Walls drawn below the flow; its extent is the view's extent when given.
  const occupancy::OccupancyMap* occupancy = nullptr;
  /// `lhmp eval-nll --per-sample` CSV (t,person_id,x,y,speed,heading,nll): the NLL heat layer.
  std::string per_sample_csv;
  /// `lhmp predict --csv` rollouts; needs `truth` (the recordings predicted on).
  std::string predictions_csv;
  const std::vector<Trajectory>* truth = nullptr;
  /// `lhmp plan --csv` paths (x_m,y_m,yaw_rad); the JSON beside each (same name, .json) is shown
  /// as its summary when it exists.
  std::vector<std::string> plan_csvs;
  std::string title = "lhmp view";
  /// Folder with leaflet.min.js (or leaflet.js), leaflet.css and images/. "" = $LHMP_LEAFLET_DIR,
  /// else /usr/share/javascript/leaflet (Debian's libjs-leaflet).
  std::string leaflet_dir;
  /// Budget for the map's arrays (bytes before base64): the cell size is the smallest of 0.5, 0.75,
  /// 1, 1.25, 1.5, 2, 2.5, 3, 4, 5, ... m whose cells × frames fit it.
  std::size_t map_budget_bytes = 2'600'000;
  /// Most rollout points kept; beyond, every k-th trajectory is kept (the page says so).
  std::size_t max_rollout_points = 400'000;
};

/// What a written page holds.
struct ViewSummary {
  std::size_t frames = 0;
  bool time_varying = false;
  double cell_m = 0.0;
  std::size_t cells = 0;            ///< exported cells (where the map answers at some frame)
  std::size_t nll_cells = 0;        ///< cells of the NLL layer
  std::size_t nll_samples = 0;      ///< per-sample rows inside the view
  std::size_t trajectories = 0;     ///< predicted trajectories shown
  std::size_t trajectories_in = 0;  ///< predicted trajectories in the CSV
  std::size_t plans = 0;
  std::size_t bytes = 0;  ///< size of the page
};

/// One frame of the slider: a time in the data's time base and its clock label ("17:00").
struct ViewFrame {
  double t_s = 0.0;
  std::string label;
  bool exact = true;  ///< false where a time-indexed sequence answers with its nearest interval
};

/// The slider's frames for this map: 24 hourly frames (local clock 00:00 … 23:00) for a NeMo
/// day-mode model or an hour-of-day sequence; 24 frames over [t_min, t_max] for a linear-time
/// NeMo model; one per interval of an absolute-time sequence; one frame otherwise (static).
std::vector<ViewFrame> viewFrames(const MapOfDynamics& map, std::optional<double> utc_offset_h);

/// The local clock offset [h] the view uses (ViewOptions::utc_offset_h or the map's own).
double viewUtcOffsetHours(const MapOfDynamics& map, std::optional<double> utc_offset_h);

/// "HH:MM" of t at the given offset.
std::string clockLabel(double t_s, double utc_offset_h);

/// The quantised mixture of one exported cell, as the page stores it (5 bytes per component, the
/// top 3 components by weight, heaviest first): weight·255, speed/0.02 m/s, heading·256/2π,
/// σ_speed/0.01 m/s, σ_heading·255/π, each rounded and clamped to [0, 255]; unused components are
/// all zero.
std::vector<std::uint8_t> quantiseMixture(const Mixture& m);

/// The Leaflet folder used (see ViewOptions::leaflet_dir); throws IoError naming the folder and the
/// package when leaflet.css or the script is missing.
std::string leafletDir(const std::string& given);

/// The page as text. Throws IoError / ParseError (naming file, line and field) / InvalidArgument.
std::string viewHtml(const MapOfDynamics& map, const ViewOptions& options,
                     ViewSummary* summary = nullptr);

/// viewHtml() written atomically to html_path.
ViewSummary writeView(const MapOfDynamics& map, const ViewOptions& options,
                      const std::string& html_path);

}  // namespace lhmp::viz
