// Layering contract (docs/architecture.md): core/ is the science and the data model and includes
// no Qt and no VTK; devices/ uses QtCore and QtSerialPort but no Qt Widgets/Gui/OpenGL and no VTK;
// widgets/ never reaches into app/; MPI is only in app/cli/mpi/. Their CMake areas must not link what
// their sources may not use.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {
// Every #include line of the sources under `root` whose header `isBad` refuses.
template <class Pred>
std::vector<std::string> includesWhere(const fs::path& root, Pred isBad) {
  const std::regex inc(R"(^\s*#\s*include\s*[<"]([^">]+)[">])");
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const auto ext = e.path().extension().string();
    if (ext != ".hpp" && ext != ".cpp" && ext != ".h" && ext != ".in") continue;
    std::ifstream in(e.path());
    std::string line;
    int n = 0;
    std::smatch m;
    while (std::getline(in, line)) {
      ++n;
      if (std::regex_search(line, m, inc) && isBad(m[1].str()))
        out.push_back(e.path().string() + ":" + std::to_string(n) + ": " + line);
    }
  }
  return out;
}

// Qt or VTK includes (QtCore-only class names too: core has no Qt at all).
std::vector<std::string> offendingIncludes(const fs::path& root) {
  const std::regex bad(R"(^(Q[A-Z]\w*|Qt\w+/|vtk\w*|QVTK\w*)(\.h)?)");
  return includesWhere(root, [&](const std::string& header) { return std::regex_search(header, bad); });
}

// Qt modules a device driver must not use: their headers are GUI.
const char* const kQtGuiModules[] = {"QtWidgets", "QtGui", "QtOpenGL", "QtOpenGLWidgets", "QtQuick", "QtQml"};

// A header of Qt Widgets, Qt Gui or OpenGL ("QWidget", "QtWidgets/QLabel", "QImage"), or of VTK.
bool isGuiOrVtkHeader(const std::string& h) {
  if (h.rfind("vtk", 0) == 0 || h.rfind("QVTK", 0) == 0) return true;
  for (const char* mod : kQtGuiModules) {
    if (h.rfind(std::string(mod) + "/", 0) == 0 || h == mod) return true;
    // A bare class header ("QWidget") lives in its module's folder under the Qt include root.
    const std::string root = MICRODOME_QT_INCLUDE_ROOT;
    if (!root.empty() && h.find('/') == std::string::npos && h.size() > 1 && h[0] == 'Q' &&
        fs::exists(fs::path(root) / mod / h))
      return true;
  }
  // Without the Qt headers at hand, the widget classes every GUI uses.
  static const std::regex known(R"(^(QWidget|QApplication|QMainWindow|QDialog|QLabel|QPushButton|QImage|QPixmap|QPainter|QGuiApplication|QOpenGL\w*)(\.h)?$)");
  return std::regex_match(h, known);
}

bool isAppHeader(const std::string& h) { return h.rfind("app/", 0) == 0 || h.find("/app/") != std::string::npos; }

std::string joined(const std::vector<std::string>& v) {
  std::string all;
  for (const auto& b : v) all += b + "\n";
  return all;
}

// The CMakeLists.txt files under `root` whose text matches `bad`.
std::vector<std::string> cmakeFilesMatching(const fs::path& root, const std::regex& bad) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().filename() != "CMakeLists.txt") continue;
    std::ifstream in(e.path());
    std::string text((std::istreambuf_iterator<char>(in)), {});
    std::smatch m;
    if (std::regex_search(text, m, bad)) out.push_back(e.path().string() + ": " + m[0].str());
  }
  return out;
}
}  // namespace

TEST(Layering, CoreIncludesNoQtOrVtkHeader) {
  const fs::path core = fs::path(MICRODOME_SOURCE_DIR) / "core";
  ASSERT_TRUE(fs::is_directory(core));
  const auto bad = offendingIncludes(core);
  std::string all;
  for (const auto& b : bad) all += b + "\n";
  EXPECT_TRUE(bad.empty()) << "core/ must not include Qt or VTK headers:\n" << all;
}

TEST(Layering, DetectorCatchesAnOffendingHeader) {
  // The check above must be able to fail: plant a file that includes QWidget and vtkActor.
  const fs::path tmp = fs::temp_directory_path() / ("md_layering_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  {
    std::ofstream(tmp / "a.cpp") << "#include <QWidget>\n#include \"vtkActor.h\"\n#include <QtWidgets/QLabel>\n#include <vector>\n";
  }
  const auto bad = offendingIncludes(tmp);
  fs::remove_all(tmp);
  EXPECT_EQ(bad.size(), 3u);
}

TEST(Layering, CoreCMakeLinksNoQtOrVtk) {
  const fs::path core = fs::path(MICRODOME_SOURCE_DIR) / "core";
  const std::regex bad(R"((Qt6?::|VTK::|\$\{VTK_LIBRARIES\}))");
  for (const auto& e : fs::recursive_directory_iterator(core)) {
    if (e.path().filename() != "CMakeLists.txt") continue;
    std::ifstream in(e.path());
    std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_FALSE(std::regex_search(text, bad)) << e.path() << " links Qt or VTK";
  }
}

TEST(Layering, DevicesIncludeNoQtWidgetsOrVtkHeader) {
  const fs::path devices = fs::path(MICRODOME_SOURCE_DIR) / "devices";
  ASSERT_TRUE(fs::is_directory(devices));
  const auto bad = includesWhere(devices, isGuiOrVtkHeader);
  EXPECT_TRUE(bad.empty()) << "devices/ must not include Qt Widgets/Gui or VTK headers:\n" << joined(bad);
}

TEST(Layering, DevicesCMakeLinksNoQtWidgetsOrVtk) {
  const fs::path devices = fs::path(MICRODOME_SOURCE_DIR) / "devices";
  const auto bad = cmakeFilesMatching(
      devices, std::regex(R"((Qt6?::(Widgets|Gui|OpenGL|OpenGLWidgets)\b|VTK::|\$\{VTK_LIBRARIES\}|microdome_widgets))"));
  EXPECT_TRUE(bad.empty()) << "devices/ must not link Qt Widgets/Gui or VTK:\n" << joined(bad);
}

TEST(Layering, WidgetsUseNothingFromApp) {
  const fs::path widgets = fs::path(MICRODOME_SOURCE_DIR) / "widgets";
  ASSERT_TRUE(fs::is_directory(widgets));
  const auto bad = includesWhere(widgets, isAppHeader);
  EXPECT_TRUE(bad.empty()) << "widgets/ must not include app/ headers:\n" << joined(bad);
  const auto links = cmakeFilesMatching(widgets, std::regex(R"(\bmicrodome_studio\b|\bmicrodome-studio\b|app/)"));
  EXPECT_TRUE(links.empty()) << "widgets/ must not link the app's targets:\n" << joined(links);
}

TEST(Layering, DeviceAndWidgetDetectorsCatchOffendingHeaders) {
  // The checks above must be able to fail: a device source with Widgets, Gui and VTK headers, and a
  // widget source with an app header.
  const fs::path tmp = fs::temp_directory_path() / ("md_layering_dev_" + std::to_string(::getpid()));
  fs::create_directories(tmp / "devices");
  fs::create_directories(tmp / "widgets");
  std::ofstream(tmp / "devices" / "d.cpp") << "#include <QWidget>\n#include <QtGui/QImage>\n#include <vtkActor.h>\n"
                                              "#include <QTimer>\n#include <QSerialPort>\n#include <QString>\n";
  std::ofstream(tmp / "devices" / "CMakeLists.txt") << "target_link_libraries(x Qt6::Core Qt6::Widgets)\n";
  std::ofstream(tmp / "widgets" / "w.cpp") << "#include \"app/studio/main_window.hpp\"\n#include \"core/util/log.hpp\"\n";
  const auto dev = includesWhere(tmp / "devices", isGuiOrVtkHeader);
  const auto devLinks = cmakeFilesMatching(tmp / "devices", std::regex(R"(Qt6?::(Widgets|Gui)\b)"));
  const auto wid = includesWhere(tmp / "widgets", isAppHeader);
  fs::remove_all(tmp);
  EXPECT_EQ(dev.size(), 3u) << joined(dev);
  EXPECT_EQ(devLinks.size(), 1u);
  EXPECT_EQ(wid.size(), 1u) << joined(wid);
}

// MPI (the distributed mosaic fit, MICRODOME_MPI) lives in app/cli/mpi/ alone: core/ knows only
// the svbrdf::Reducer interface, and no other area includes or links MPI.
bool isMpiHeader(const std::string& h) { return h == "mpi.h" || h == "mpi++.h" || h == "mpicxx.h" || h.rfind("openmpi/", 0) == 0; }

TEST(Layering, MpiOnlyInTheCliMpiFolder) {
  const fs::path src = MICRODOME_SOURCE_DIR;
  const fs::path allowed = src / "app" / "cli" / "mpi";
  std::vector<std::string> bad;
  for (const char* area : {"core", "devices", "widgets", "app"}) {
    if (!fs::is_directory(src / area)) continue;
    for (const auto& b : includesWhere(src / area, isMpiHeader))
      if (b.rfind(allowed.string() + "/", 0) != 0) bad.push_back(b);
  }
  EXPECT_TRUE(bad.empty()) << "only app/cli/mpi/ may include MPI headers:\n" << joined(bad);
  const std::regex links(R"(MPI::|\$\{MPI_\w*LIBRARIES\})");
  std::vector<std::string> linked;
  for (const char* area : {"core", "devices", "widgets", "app"}) {
    if (!fs::is_directory(src / area)) continue;
    for (const auto& l : cmakeFilesMatching(src / area, links))
      if (l.rfind((src / "app" / "cli" / "CMakeLists.txt").string() + ":", 0) != 0) linked.push_back(l);
  }
  EXPECT_TRUE(linked.empty()) << "only app/cli links MPI:\n" << joined(linked);
}

TEST(Layering, MpiDetectorCatchesAnOffendingHeader) {
  const fs::path tmp = fs::temp_directory_path() / ("md_layering_mpi_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::ofstream(tmp / "a.cpp") << "#include <mpi.h>\n#include \"openmpi/ompi/mpi/cxx/mpicxx.h\"\n#include \"mpi/mpi_reducer.hpp\"\n";
  std::ofstream(tmp / "CMakeLists.txt") << "target_link_libraries(x PRIVATE MPI::MPI_CXX)\n";
  const auto bad = includesWhere(tmp, isMpiHeader);
  const auto links = cmakeFilesMatching(tmp, std::regex(R"(MPI::|\$\{MPI_\w*LIBRARIES\})"));
  fs::remove_all(tmp);
  EXPECT_EQ(bad.size(), 2u) << joined(bad);
  EXPECT_EQ(links.size(), 1u);
}
