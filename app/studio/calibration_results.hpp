#pragma once
// What the calibration wizard shows of a calibration: the detection overlaid on the capture, the
// result plots and the key figures, read from the report md::calibration::calibratePart returns (the JSON
// `microdome calibrate <part> --json` prints) and from calibration.json's sections. The reports'
// shapes are read tolerantly: a field that is missing draws nothing, and positions may be [x, y]
// arrays or {"x_px", "y_px"} / {"x", "y"} objects.
#include <QColor>
#include <QPointF>
#include <QRectF>
#include <QString>
#include <QVector>
#include <optional>
#include <utility>

#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"

namespace md::widgets {
class ChartView;
}

namespace md::studio {

class CalibrationOverlay;

// A key figure: what it is, its value as text, and the value (NaN for a non-numeric one).
struct CalibrationFigure {
  QString name;
  QString text;
  double value = 0;
};

// [x, y], {"x_px", "y_px"}, {"x", "y"}, {"col", "row"} or {"center_px"/"centre_px": [x, y]}.
std::optional<QPointF> jsonPoint(const Json& j);
// [x, y, w, h] or {"x", "y", "width"/"w", "height"/"h"}.
std::optional<QRectF> jsonRect(const Json& j);

// Draws the part's detection from its report over the overlay (clears it first; the image is left
// as it is): lights / stray: the ball's outline and each LED's highlight; color: the patches with
// their ΔE00; resolution: the edge's region. Returns the number of shapes drawn.
int drawDetection(const std::string& part, const Json& report, CalibrationOverlay& overlay);

// Plots the part's result (clears the chart first): lights: the LED map, measured against nominal
// (x, y in mm, the rig's nominal positions from `nominal`); intensity: each LED's RGB intensity;
// color: ΔE00 per patch as bars; resolution: the MTF per channel; stray: the ratio of scattered to
// direct light against the zenith angle. Returns false when the report has nothing to plot.
bool plotResult(const std::string& part, const Json& report, const Rig& nominal, md::widgets::ChartView& chart);

// The key figures of a report (the page's result line): the part's headline figures and its
// "truth" comparison when the capture was simulated.
QVector<CalibrationFigure> reportFigures(const std::string& part, const Json& report);
// The key figures of a calibration.json section (the Summary's comparison): lights: LEDs and their
// mean displacement from `nominal`; stage: the tilt from the camera axis; intensity: LEDs and the
// intensity spread; color: ΔE00 and the matrix's diagonal; resolution: PSF sigma and MTF50;
// stray: zenith and grazing ratios; then the section's other numbers.
QVector<CalibrationFigure> sectionFigures(const std::string& section, const Json& value, const Rig& nominal);

}  // namespace md::studio
