#include "app/studio/calibration_results.hpp"

#include <QCoreApplication>
#include <QRectF>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vtkAxis.h>
#include <vtkChartXY.h>
#include <vtkDoubleArray.h>
#include <vtkPlot.h>
#include <vtkPlotBar.h>
#include <vtkTable.h>

#include "app/studio/calibration_overlay.hpp"
#include "widgets/fitview/chart_view.hpp"

namespace md::studio {

namespace {
QString tr(const char* s) { return QCoreApplication::translate("md::studio::CalibrationResults", s); }

const Json* member(const Json& j, std::initializer_list<const char*> names) {
  if (!j.is_object()) return nullptr;
  for (const char* n : names) {
    auto it = j.find(n);
    if (it != j.end() && !it->is_null()) return &*it;
  }
  return nullptr;
}

std::optional<double> number(const Json& j, std::initializer_list<const char*> names) {
  const Json* v = member(j, names);
  if (v && v->is_number()) return v->get<double>();
  return std::nullopt;
}

// A report's detection may sit at its top level, or in its first placement / detection object.
std::vector<const Json*> scopes(const Json& report) {
  std::vector<const Json*> s{&report};
  for (const char* k : {"detection", "ball_fit"})
    if (const Json* d = member(report, {k}); d && d->is_object()) s.push_back(d);
  for (const char* k : {"placements", "captures", "sessions"})
    if (const Json* p = member(report, {k}); p && p->is_array() && !p->empty() && p->front().is_object()) s.push_back(&p->front());
  return s;
}

std::optional<Eigen::Vector3d> vec3(const Json* j) {
  if (!j || !j->is_array() || j->size() != 3) return std::nullopt;
  for (const auto& v : *j)
    if (!v.is_number()) return std::nullopt;
  return Eigen::Vector3d((*j)[0].get<double>(), (*j)[1].get<double>(), (*j)[2].get<double>());
}

QString fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return QStringLiteral("–");
  const double a = std::abs(v);
  if (a != 0 && (a < 1e-3 || a >= 1e6)) return QString::number(v, 'e', 2);
  return QString::number(v, 'g', prec);
}

const Json* ledArray(const Json& report) {
  for (const Json* s : scopes(report))
    if (const Json* l = member(*s, {"leds", "lights", "highlights"}); l && l->is_array()) return l;
  return nullptr;
}

int ledId(const Json& led, int fallback) {
  if (const auto v = number(led, {"id", "led", "index"})) return int(*v);
  return fallback;
}

// Adds the numbers of `j` (and one level of nested objects: "mtf50.lum") not named yet.
void addNumbers(const Json& j, const QString& prefix, QVector<CalibrationFigure>& out, std::set<QString>& seen, int depth,
                size_t limit) {
  if (!j.is_object()) return;
  for (auto it = j.begin(); it != j.end() && out.size() < int(limit); ++it) {
    const QString key = prefix + QString::fromStdString(it.key());
    if (it->is_number() && !it->is_boolean()) {
      if (it.key() == "revision" || it.key() == "version") continue;
      if (seen.insert(key).second) out.push_back({key, fmt(it->get<double>(), 4), it->get<double>()});
    } else if (it->is_object() && depth > 0) {
      addNumbers(*it, key + QStringLiteral("."), out, seen, depth - 1, limit);
    }
  }
}

void addFigure(QVector<CalibrationFigure>& out, std::set<QString>& seen, const QString& name, double v, const QString& unit = {}) {
  if (!std::isfinite(v) || !seen.insert(name).second) return;
  out.push_back({name, fmt(v, 4) + (unit.isEmpty() ? QString() : QStringLiteral(" ") + unit), v});
}

constexpr double kPi = 3.14159265358979323846;
const QColor kRed(214, 39, 40), kGreen(44, 160, 44), kBlue(31, 119, 180), kGrey(90, 90, 90), kOrange(255, 127, 14);
}  // namespace

std::optional<QPointF> jsonPoint(const Json& j) {
  if (j.is_array() && j.size() >= 2 && j[0].is_number() && j[1].is_number()) return QPointF(j[0].get<double>(), j[1].get<double>());
  if (!j.is_object()) return std::nullopt;
  const auto x = number(j, {"x_px", "x", "col", "cx_px", "cx"});
  const auto y = number(j, {"y_px", "y", "row", "cy_px", "cy"});
  if (x && y) return QPointF(*x, *y);
  if (const Json* c = member(j, {"center_px", "centre_px", "position_px", "highlight_px"})) return jsonPoint(*c);
  return std::nullopt;
}

std::optional<QRectF> jsonRect(const Json& j) {
  if (j.is_array() && j.size() == 4 && std::all_of(j.begin(), j.end(), [](const Json& v) { return v.is_number(); }))
    return QRectF(j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), j[3].get<double>());
  if (!j.is_object()) return std::nullopt;
  const auto x = number(j, {"x"}), y = number(j, {"y"}), w = number(j, {"width", "w"}), h = number(j, {"height", "h"});
  if (x && y && w && h) return QRectF(*x, *y, *w, *h);
  return std::nullopt;
}

int drawDetection(const std::string& part, const Json& report, CalibrationOverlay& overlay) {
  overlay.clearShapes();
  int n = 0;
  if (part == "lights" || part == "stray") {
    // the ball: a "ball" object, or a placement with its centre and radius
    std::optional<QPointF> centre;
    std::optional<double> radius;
    const Json* where = nullptr;
    for (const Json* s : scopes(report)) {
      for (const Json* b : {member(*s, {"ball", "chrome_ball"}), s}) {
        if (!b || !b->is_object()) continue;
        const Json* c = member(*b, {"centre_px", "center_px"});
        const auto r = number(*b, {"radius_px", "r_px"});
        if (c && r) {
          centre = jsonPoint(*c);
          radius = r;
          where = b;
          break;
        }
      }
      if (centre) break;
    }
    if (centre && radius) {
      overlay.addCircle(*centre, *radius, QColor(0, 230, 255), tr("ball"));
      ++n;
    }
    if (const Json* leds = ledArray(report)) {
      // the ball's centre in mm (camera frame), to place the highlights of LEDs located in 3-D
      std::optional<Eigen::Vector3d> centre_mm;
      if (where) centre_mm = vec3(member(*where, {"centre_mm", "center_mm"}));
      for (const Json& l : *leds) {
        const Json* h = member(l, {"highlight_px", "highlight", "image_px"});
        std::optional<QPointF> p = h ? jsonPoint(*h) : std::nullopt;
        if (!p && centre && radius && centre_mm)
          if (const auto pos = vec3(member(l, {"position_mm"}))) {
            // the mirror point of the measured direction: normal = half-way between it and the view
            const Eigen::Vector3d d = (*pos - *centre_mm).normalized();
            const Eigen::Vector3d nrm = (d + Eigen::Vector3d::UnitZ()).normalized();
            p = QPointF(centre->x() + *radius * nrm.x(), centre->y() - *radius * nrm.y());
          }
        if (p) {
          const bool rejected = l.value("rejected", false) || (l.contains("used") && l["used"].is_boolean() && !l["used"].get<bool>());
          overlay.addPoint(*p, rejected ? QColor(255, 60, 60) : QColor(255, 220, 0));
          ++n;
        }
      }
    }
  } else if (part == "color") {
    const Json* patches = nullptr;
    for (const Json* s : scopes(report))
      if ((patches = member(*s, {"patches", "per_patch"})) && patches->is_array()) break;
    if (!patches || !patches->is_array())
      if (const Json* chart = member(report, {"chart"})) patches = member(*chart, {"patches"});
    if (patches && patches->is_array()) {
      int i = 0;
      for (const Json& p : *patches) {
        ++i;
        const Json* r = member(p, {"rect_px", "sample_rect_px", "rect"});
        const auto rect = r ? jsonRect(*r) : std::nullopt;
        if (!rect) continue;
        const auto de = number(p, {"delta_e00", "delta_e"});
        QColor c = !de ? QColor(255, 255, 255) : *de <= 2 ? QColor(60, 230, 60) : *de <= 5 ? QColor(255, 200, 0) : QColor(255, 60, 60);
        overlay.addRect(*rect, c, de ? QString::number(*de, 'f', 1) : QString::number(i));
        ++n;
      }
    }
  } else if (part == "resolution") {
    const Json* roi = member(report, {"roi", "roi_px"});
    if (const auto r = roi ? jsonRect(*roi) : std::nullopt) {
      QString label = tr("edge");
      if (const Json* e = member(report, {"edge"}))
        if (const auto a = number(*e, {"angle_deg"})) label = tr("edge %1°").arg(*a, 0, 'f', 2);
      overlay.addRect(*r, QColor(0, 230, 255), label);
      ++n;
    }
  }
  return n;
}

bool plotResult(const std::string& part, const Json& report, const Rig& nominal, md::widgets::ChartView& chart) {
  chart.clearSeries();
  chart.setLogY(false);
  chart.setTitle(QString());
  if (part == "lights") {
    const Json* leds = ledArray(report);
    if (!leds) return false;
    std::map<int, const Light*> byId;
    for (const Light& l : nominal.lights) byId[l.id] = &l;
    std::vector<double> mx, my, nx, ny;
    int i = 0;
    for (const Json& l : *leds) {
      const auto p = vec3(member(l, {"position_mm", "measured_mm"}));
      const int id = ledId(l, i++);
      if (!p) continue;
      mx.push_back(p->x());
      my.push_back(p->y());
      const Json* nom = member(l, {"nominal_mm", "nominal_position_mm"});
      if (const auto np = vec3(nom)) {
        nx.push_back(np->x());
        ny.push_back(np->y());
      } else if (auto it = byId.find(id); it != byId.end()) {
        nx.push_back(it->second->position_mm.x());
        ny.push_back(it->second->position_mm.y());
      }
    }
    if (mx.empty()) return false;
    chart.setTitle(tr("LED positions, seen from above"));
    chart.setAxisTitles(tr("x (mm)"), tr("y (mm)"));
    if (!nx.empty()) chart.addSeries(nx, ny, kGrey, tr("nominal"), md::widgets::ChartView::Style::Points);
    chart.addSeries(mx, my, kRed, tr("measured"), md::widgets::ChartView::Style::Points);
    return true;
  }
  if (part == "intensity") {
    const Json* leds = ledArray(report);
    if (!leds) return false;
    std::vector<double> x, r, g, b;
    int i = 0;
    for (const Json& l : *leds) {
      const auto v = vec3(member(l, {"intensity_rgb", "rgb"}));
      const int id = ledId(l, i++);
      if (!v) continue;
      x.push_back(id);
      r.push_back(v->x());
      g.push_back(v->y());
      b.push_back(v->z());
    }
    if (x.empty()) return false;
    chart.setTitle(tr("LED intensity (relative)"));
    chart.setAxisTitles(tr("LED"), tr("intensity"));
    chart.addSeries(x, r, kRed, tr("R"), md::widgets::ChartView::Style::Points);
    chart.addSeries(x, g, kGreen, tr("G"), md::widgets::ChartView::Style::Points);
    chart.addSeries(x, b, kBlue, tr("B"), md::widgets::ChartView::Style::Points);
    return true;
  }
  if (part == "color") {
    const Json* patches = member(report, {"patches", "per_patch"});
    if (!patches || !patches->is_array()) return false;
    std::vector<double> x, de;
    int i = 0;
    for (const Json& p : *patches) {
      ++i;
      if (const auto v = number(p, {"delta_e00", "delta_e"})) {
        x.push_back(i);
        de.push_back(*v);
      }
    }
    if (x.empty()) return false;
    chart.setTitle(tr("ΔE00 per patch"));
    chart.setAxisTitles(tr("patch"), tr("ΔE00"));
    // the bars (vtkPlotBar, on the chart directly: ChartView draws lines and points)
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> ax, ay;
    ax->SetName("patch");
    ay->SetName("dE00");
    for (size_t k = 0; k < x.size(); ++k) {
      ax->InsertNextValue(x[k]);
      ay->InsertNextValue(de[k]);
    }
    table->AddColumn(ax);
    table->AddColumn(ay);
    vtkPlot* bar = chart.chart()->AddPlot(vtkChart::BAR);
    bar->SetInputData(table, 0, 1);
    bar->SetColor(kBlue.red(), kBlue.green(), kBlue.blue(), 255);
    bar->SetLabel("ΔE00");
    chart.addSeries({0.5, double(i) + 0.5}, {2.0, 2.0}, kRed, tr("target 2"));
    chart.setIntegerX(1, i);
    // the y axis over the bars too (ChartView scales to its own series: the target line)
    const double top = std::max(2.0, *std::max_element(de.begin(), de.end()));
    vtkAxis* y = chart.chart()->GetAxis(vtkAxis::LEFT);
    y->SetBehavior(vtkAxis::FIXED);
    y->SetRange(0.0, top * 1.35);
    return true;
  }
  if (part == "resolution") {
    const Json* curves = member(report, {"curves"});
    if (!curves || !curves->is_object()) return false;
    const Json* f = member(*curves, {"frequency"});
    if (!f || !f->is_array()) return false;
    const auto freq = f->get<std::vector<double>>();
    bool any = false;
    const std::pair<const char*, QColor> channels[] = {{"r", kRed}, {"g", kGreen}, {"b", kBlue}, {"lum", kGrey}};
    for (const auto& [name, color] : channels) {
      const Json* c = member(*curves, {name});
      if (!c || !c->is_array() || c->size() != freq.size()) continue;
      std::vector<double> x, y;
      for (size_t k = 0; k < freq.size(); ++k)
        if (freq[k] <= 1.0 && (*c)[k].is_number()) {  // up to twice the Nyquist frequency
          x.push_back(freq[k]);
          y.push_back((*c)[k].get<double>());
        }
      chart.addSeries(x, y, color, QString::fromLatin1(name).toUpper());
      any = true;
    }
    if (!any) return false;
    chart.setTitle(tr("MTF per channel"));
    chart.setAxisTitles(tr("frequency (cycles/pixel)"), tr("MTF"));
    chart.addSeries({0.0, 1.0}, {0.5, 0.5}, kOrange, tr("MTF50"));
    return true;
  }
  if (part == "stray") {
    // an array of {zenith..., ratio...} entries anywhere at the top level
    for (auto it = report.begin(); report.is_object() && it != report.end(); ++it) {
      if (!it->is_array() || it->empty() || !it->front().is_object()) continue;
      std::vector<double> z, r;
      for (const Json& e : *it) {
        std::optional<double> zv, rv;
        for (auto jt = e.begin(); jt != e.end(); ++jt) {
          if (!jt->is_number()) continue;
          if (jt.key().find("zenith") != std::string::npos || jt.key().find("polar") != std::string::npos) zv = jt->get<double>();
          else if (jt.key().find("ratio") != std::string::npos || jt.key() == "stray") rv = jt->get<double>();
        }
        if (zv && rv) {
          z.push_back(*zv);
          r.push_back(*rv);
        }
      }
      if (z.empty()) continue;
      chart.setTitle(tr("Stray light against the LED's zenith angle"));
      chart.setAxisTitles(tr("zenith angle (deg)"), tr("scattered / direct"));
      chart.addSeries(z, r, kRed, tr("measured"), md::widgets::ChartView::Style::Points);
      const auto zen = number(report, {"zenith"}), gr = number(report, {"grazing"});
      if (zen && gr) {
        std::vector<double> mz, mr;
        for (int d = 0; d <= 90; d += 5) {
          mz.push_back(d);
          mr.push_back(*zen + (*gr - *zen) * d / 90.0);  // Rig::strayIrradiance's fraction
        }
        chart.addSeries(mz, mr, kGrey, tr("model"));
      }
      return true;
    }
    return false;
  }
  return false;
}

QVector<CalibrationFigure> reportFigures(const std::string& part, const Json& report) {
  QVector<CalibrationFigure> out;
  std::set<QString> seen;
  if (!report.is_object()) return out;
  auto pick = [&](const Json& j, std::initializer_list<const char*> names, const QString& unit = {}) {
    for (const char* n : names)
      if (const auto v = number(j, {n})) addFigure(out, seen, QString::fromLatin1(n), *v, unit);
  };
  if (part == "lights") pick(report, {"mean_error_deg", "mean_error_mm", "leds_used", "residual_rms_deg", "mean_residual_deg"});
  if (part == "stage") pick(report, {"tilt_deg", "azimuth_deg", "error_deg", "sigma_deg"});
  if (part == "intensity") pick(report, {"leds_used", "residual_rms", "flat_field_min", "flat_field_max"});
  if (part == "color") {
    pick(report, {"mean_delta_e00", "max_delta_e00", "mean", "max"});
    if (const Json* d = member(report, {"delta_e00"})) addNumbers(*d, QStringLiteral("delta_e00."), out, seen, 0, 6);
  }
  if (part == "resolution") {
    if (const Json* m = member(report, {"mtf50"})) addNumbers(*m, QStringLiteral("mtf50."), out, seen, 0, 8);
    if (const Json* m = member(report, {"psf_sigma_px"})) addNumbers(*m, QStringLiteral("psf_sigma_px."), out, seen, 0, 8);
  }
  if (part == "stray") pick(report, {"zenith", "grazing"});
  if (const Json* t = member(report, {"truth"})) addNumbers(*t, QStringLiteral("truth."), out, seen, 1, out.size() + 8);
  addNumbers(report, QString(), out, seen, 0, 14);
  return out;
}

QVector<CalibrationFigure> sectionFigures(const std::string& section, const Json& value, const Rig& nominal) {
  QVector<CalibrationFigure> out;
  std::set<QString> seen;
  if (!value.is_object()) return out;
  const Json* leds = member(value, {"leds", "lights"});
  if (section == "lights" && leds && leds->is_array()) {
    std::map<int, const Light*> byId;
    for (const Light& l : nominal.lights) byId[l.id] = &l;
    double sum = 0;
    int n = 0, i = 0;
    for (const Json& l : *leds) {
      const auto p = vec3(member(l, {"position_mm"}));
      const int id = ledId(l, i++);
      if (!p) continue;
      if (auto it = byId.find(id); it != byId.end()) {
        sum += (*p - it->second->position_mm).norm();
        ++n;
      }
    }
    addFigure(out, seen, tr("LEDs located"), double(leds->size()));
    if (n > 0) addFigure(out, seen, tr("mean shift from nominal"), sum / n, QStringLiteral("mm"));
  }
  if (section == "stage")
    if (const auto nrm = vec3(member(value, {"normal"}))) {
      const double tilt = std::acos(std::clamp(nrm->normalized().z(), -1.0, 1.0)) * 180.0 / kPi;
      addFigure(out, seen, tr("tilt from the camera axis"), tilt, QStringLiteral("°"));
    }
  if (section == "intensity" && leds && leds->is_array()) {
    std::vector<double> m;
    for (const Json& l : *leds)
      if (const auto v = vec3(member(l, {"intensity_rgb"}))) m.push_back(v->mean());
    if (!m.empty()) {
      double mean = 0, var = 0;
      for (double v : m) mean += v;
      mean /= double(m.size());
      for (double v : m) var += (v - mean) * (v - mean);
      addFigure(out, seen, tr("LEDs measured"), double(m.size()));
      addFigure(out, seen, tr("intensity spread"), 100.0 * std::sqrt(var / double(m.size())) / mean, QStringLiteral("%"));
    }
  }
  if (section == "color") {
    if (const Json* m = member(value, {"matrix"}); m && m->is_array() && m->size() == 3) {
      QStringList diag;
      for (int k = 0; k < 3; ++k)
        if ((*m)[k].is_array() && (*m)[k].size() == 3 && (*m)[k][k].is_number()) diag << fmt((*m)[k][k].get<double>());
      if (diag.size() == 3 && seen.insert(tr("matrix diagonal")).second)
        out.push_back({tr("matrix diagonal"), diag.join(QStringLiteral(", ")), std::nan("")});
    }
    if (const Json* s = member(value, {"space"}); s && s->is_string() && seen.insert(tr("space")).second)
      out.push_back({tr("space"), QString::fromStdString(s->get<std::string>()), std::nan("")});
    if (const Json* d = member(value, {"delta_e00"})) addNumbers(*d, QStringLiteral("delta_e00."), out, seen, 0, 6);
  }
  if (section == "resolution") {
    if (const Json* s = member(value, {"psf_sigma_px"}); s && s->is_array() && s->size() == 3) {
      const char* names[] = {"R", "G", "B"};
      for (int k = 0; k < 3; ++k)
        if ((*s)[k].is_number()) addFigure(out, seen, tr("PSF sigma %1").arg(QLatin1String(names[k])), (*s)[k].get<double>(), QStringLiteral("px"));
    }
    if (const Json* m = member(value, {"mtf50"})) addNumbers(*m, QStringLiteral("MTF50 "), out, seen, 0, 12);
  }
  addNumbers(value, QString(), out, seen, 0, 16);
  return out;
}

}  // namespace md::studio
