// microdome-studio: the desktop studio.
//   microdome-studio [--open SESSION] [--image FILE] [--lang de] [--screenshot FILE] [--settings FILE.ini]
// Exit codes: 0 ok, 1 screenshot failed, 2 no display (use the headless `microdome` CLI),
//             3 bad command line.
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QImage>
#include <QSurfaceFormat>
#include <QThread>
#include <QTimer>
#include <cstdio>

#include "app/studio/main_window.hpp"
#include "app/studio/translations.hpp"
#include "app/studio/versions.hpp"
#include "core/util/log.hpp"
#include "microdome/version.hpp"
#include "widgets/domeview/dome_view.hpp"
#include "widgets/imageview/image_view.hpp"
#include "widgets/session/session_panel.hpp"
#include "widgets/vtkview/vtk_view.hpp"

namespace {

bool haveDisplay() {
  return !qEnvironmentVariableIsEmpty("DISPLAY") || !qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") ||
         !qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM");
}

QStringList rawArgs(int argc, char** argv) {
  QStringList a;
  for (int i = 0; i < argc; ++i) a << QString::fromLocal8Bit(argv[i]);
  return a;
}

struct Options {
  QCommandLineOption open{QStringLiteral("open"), QString(), QStringLiteral("SESSION")};
  QCommandLineOption image{QStringLiteral("image"), QString(), QStringLiteral("FILE")};
  QCommandLineOption lang{QStringLiteral("lang"), QString(), QStringLiteral("LANG")};
  QCommandLineOption screenshot{QStringLiteral("screenshot"), QString(), QStringLiteral("FILE")};
  QCommandLineOption settings{QStringLiteral("settings"), QString(), QStringLiteral("FILE")};
};

// Built after the translators are installed, so --help is translated too.
void setUpParser(QCommandLineParser& p, Options& o) {
  p.setApplicationDescription(QCoreApplication::translate(
      "main", "MicroDome Studio: capture and inspect microscale reflectance and normals."));
  p.addHelpOption();
  p.addVersionOption();
  o.open.setDescription(QCoreApplication::translate("main", "Open the session folder SESSION."));
  o.image.setDescription(QCoreApplication::translate("main", "Show FILE (OpenEXR, PNG, TIFF, JPEG) in the Image panel."));
  o.lang.setDescription(QCoreApplication::translate("main", "User interface language (en, de); default: the system's."));
  o.screenshot.setDescription(QCoreApplication::translate(
      "main", "Render the window once the 3D view has painted, save it to FILE (PNG) and exit."));
  o.settings.setDescription(QCoreApplication::translate("main", "Read and write the settings in FILE (INI) instead of the user's."));
  p.addOption(o.open);
  p.addOption(o.image);
  p.addOption(o.lang);
  p.addOption(o.screenshot);
  p.addOption(o.settings);
  p.addPositionalArgument(QStringLiteral("session"), QCoreApplication::translate("main", "A session folder to open (like --open)."),
                          QStringLiteral("[session]"));
}

void setAppInfo() {
  QCoreApplication::setOrganizationName(QStringLiteral("MicroDome"));
  QCoreApplication::setApplicationName(QStringLiteral("microdome-studio"));
  QCoreApplication::setApplicationVersion(QString::fromLatin1(md::kVersion));
}

int noDisplay(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  setAppInfo();
  md::studio::installTranslations(md::studio::chooseLanguage(rawArgs(argc, argv)));
  QCommandLineParser parser;
  Options o;
  setUpParser(parser, o);
  parser.process(app);  // --help and --version work without a display
  const QString msg = QCoreApplication::translate(
      "main",
      "microdome-studio: no display found (DISPLAY and WAYLAND_DISPLAY are not set).\n"
      "The studio needs a graphical session. For headless work use the command-line tool\n"
      "`microdome` (run `microdome --help`; e.g. `microdome session check DIR`).\n"
      "To run the studio without a screen: `xvfb-run -a microdome-studio`.\n");
  std::fputs(msg.toLocal8Bit().constData(), stderr);
  return 2;
}

// Waits (processing events) until the dome view has painted a frame, then grabs the window.
int takeScreenshot(md::studio::MainWindow& w, const QString& file) {
  QElapsedTimer t;
  t.start();
  while (w.domeView()->framesRendered() == 0 && t.elapsed() < 30000) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 50);
    QThread::msleep(5);
  }
  if (w.domeView()->framesRendered() == 0) {
    std::fprintf(stderr, "microdome-studio: the 3D view did not paint within 30 s; no screenshot\n");
    return 1;
  }
  // Let the other panels (session check, image load) settle.
  QElapsedTimer settle;
  settle.start();
  while (settle.elapsed() < 800 || (w.sessionPanel()->isChecking() && settle.elapsed() < 10000) ||
         (w.imageView()->isLoading() && settle.elapsed() < 10000)) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 50);
    QThread::msleep(5);
  }
  const QImage img = w.grab().toImage();
  if (img.isNull() || !img.save(file)) {
    std::fprintf(stderr, "microdome-studio: could not write the screenshot to %s\n", file.toLocal8Bit().constData());
    return 1;
  }
  std::fprintf(stdout, "screenshot %dx%d written to %s\n", img.width(), img.height(), file.toLocal8Bit().constData());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (!haveDisplay()) return noDisplay(argc, argv);

  md::widgets::VtkView::setDefaultSurfaceFormat();  // before the QApplication (VTK needs GL 3.2 core)
  QApplication app(argc, argv);
  setAppInfo();
  const QString lang = md::studio::chooseLanguage(QCoreApplication::arguments());
  const bool translated = md::studio::installTranslations(lang);

  QCommandLineParser parser;
  Options o;
  setUpParser(parser, o);
  parser.process(app);
  if (!translated && parser.isSet(o.lang))
    md::log::warning("studio", "no translation for language '" + lang.toStdString() + "'; using English");

  QString session = parser.value(o.open);
  if (session.isEmpty() && !parser.positionalArguments().isEmpty()) session = parser.positionalArguments().front();

  md::studio::StudioOptions options;
  options.settings_file = parser.value(o.settings);
  md::studio::MainWindow w(options);
  md::log::info("studio", std::string("MicroDome Studio ") + md::kVersion + " started (language " + lang.toStdString() + ")");
  if (!session.isEmpty()) w.openSession(session, /*quiet=*/parser.isSet(o.screenshot));
  if (parser.isSet(o.image)) w.openImage(parser.value(o.image));
  w.show();

  if (parser.isSet(o.screenshot)) {
    const int rc = takeScreenshot(w, parser.value(o.screenshot));
    w.saveSettings();
    return rc;
  }
  return app.exec();
}
