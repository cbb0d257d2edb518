#pragma once
// The mosaic plan (docs/mosaic.md): tiles with a chosen overlap over a rectangle or a polygon of
// the sample (mm, the sample's own frame: x right along image columns, y up in the image), their
// visiting order (serpentine rows, improved by 2-opt on the travel) and their focus (one fixed Z,
// a focus map interpolated from a few measured points, or autofocus per tile at capture).
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "core/util/json_util.hpp"

namespace md::mosaic {

// One tile: an ordinary session captured with the field centre at (x_mm, y_mm) of the sample.
// Row 0 is the top row (largest y), column 0 the leftmost (smallest x).
struct Tile {
  std::string id;  // "r00c01" (tileId(row, col))
  int row = 0, col = 0;
  double x_mm = 0, y_mm = 0;  // stage XY: the sample point under the field centre
  double z_um = 0;            // focus (planned; autofocus refines it at capture)
};
// "r<row>c<col>", two digits each (three when the plan has 100 or more rows or columns).
std::string tileId(int row, int col, int digits = 2);

// The region to cover, in mm of the sample frame.
struct Region {
  enum class Kind { Rect, Polygon };
  Kind kind = Kind::Rect;
  // Rect: two corners {x0,y0}, {x1,y1} (x0 < x1, y0 < y1). Polygon: its vertices in order (>= 3).
  std::vector<cv::Point2d> points_mm;

  static Region rect(double x0, double y0, double x1, double y1);
  static Region polygon(std::vector<cv::Point2d> vertices_mm);
  // The vertices as a closed outline (a rect's 4 corners, counter-clockwise from (x0,y0)).
  std::vector<cv::Point2d> outline() const;
  cv::Rect2d bounds() const;  // x, y = min corner (mm)
  double area_mm2() const;
  bool contains(cv::Point2d p_mm) const;
  // Area (mm^2) of the intersection of the region with an axis-aligned rectangle.
  double overlapArea(const cv::Rect2d& r_mm) const;
  // InputError (where = `where`, field "region") for an empty rectangle, fewer than 3 vertices, a
  // zero-area or self-intersecting polygon (naming the two edges and where they cross), non-finite numbers.
  void validate(const std::string& where = "mosaic plan") const;
  Json toJson() const;  // {"kind":"rect","rect_mm":[x0,y0,x1,y1]} or {"kind":"polygon","points_mm":[[x,y],...]}
  static Region fromJson(const JsonRef& j);
};

enum class VisitOrder { Serpentine, Shortest };  // "serpentine", "shortest" (serpentine + 2-opt)
std::string visitOrderName(VisitOrder o);
VisitOrder visitOrderFromName(const std::string& name);  // InputError for another name

struct FocusPoint {
  double x_mm = 0, y_mm = 0, z_um = 0;
};

// How each tile's Z is chosen.
struct FocusSpec {
  enum class Mode { Fixed, Map, Autofocus };
  Mode mode = Mode::Fixed;
  double z_um = 0;                // Fixed: every tile's Z; Autofocus: the start of each tile's search
  std::vector<FocusPoint> points;  // Map: the measured points (>= 1)
  // Map: "auto" (1 point: constant; 2: inverse distance; 3..5: least-squares plane; 6 or more:
  // thin-plate spline), or "plane", "idw", "tps".
  std::string method = "auto";
  void validate(const std::string& where = "mosaic plan") const;
  Json toJson() const;
  static FocusSpec fromJson(const JsonRef& j);
};
std::string focusModeName(FocusSpec::Mode m);
FocusSpec::Mode focusModeFromName(const std::string& name);

// The Z (µm) of the focus at a point: Fixed and Autofocus give z_um; Map interpolates its points.
// InputError for a map whose plane is undetermined (3..5 collinear points).
double focusAt(const FocusSpec& f, double x_mm, double y_mm);

// The stage's XY travel (mm, sample frame of the home position). Defaults: a 25 mm Zaber stage
// centred on the home field (-12.5 .. 12.5 mm on both axes); a rig file may give its own.
struct StageTravel {
  double x_min_mm = -12.5, x_max_mm = 12.5, y_min_mm = -12.5, y_max_mm = 12.5;
  void validate(const std::string& where = "mosaic plan") const;
  Json toJson() const;
  static StageTravel fromJson(const JsonRef& j);
};

struct PlanOptions {
  Region region;
  double overlap = 0.2;      // fraction of the field shared by neighbouring tiles (each axis)
  int field_w = 512, field_h = 512;  // tile size in px (the camera's)
  double pitch_um = 0.62;    // µm per px on the sample
  VisitOrder order = VisitOrder::Shortest;
  FocusSpec focus;
  StageTravel travel;
  // The overlap registration needs: at least this fraction of the field and this many px.
  double min_overlap_fraction = 0.10;
  int min_overlap_px = 32;
  // InputError naming the option: overlap outside [min, 0.9) or under min_overlap_px (saying how many
  // px it is), field size, pitch, region, focus, travel.
  void validate(const std::string& where = "mosaic plan") const;
  // plan in mosaic.json: {region, overlap, field_px [W,H], pitch_um, order, focus, travel, ...}
  Json toJson() const;
  static PlanOptions fromJson(const JsonRef& j);
};

struct Plan {
  PlanOptions options;
  int rows = 0, cols = 0;       // the grid (tiles outside the region are left out)
  std::vector<Tile> tiles;      // in visiting order
  double travel_mm = 0;         // total XY travel from the first tile to the last in this order
  double serpentine_travel_mm = 0;  // the same for the plain serpentine order
  double step_x_mm = 0, step_y_mm = 0;  // centre-to-centre distance of neighbouring tiles
};

// Lays out the grid over the region's bounding box, centred on it: step = field (1 - overlap), as
// few columns and rows as cover the box; keeps the tiles whose field overlaps the region (a positive
// area), orders them, gives each its Z, and checks that every tile's stage position lies within the
// travel (InputError naming the tile, its position and the limits).
Plan makePlan(const PlanOptions& options);

// Total XY distance (mm) of visiting `tiles` in their order.
double travelLength(const std::vector<Tile>& tiles);
// Improves an open path (the first tile stays first) by 2-opt moves until none shortens it.
void improveOrder2Opt(std::vector<Tile>& tiles);

}  // namespace md::mosaic
