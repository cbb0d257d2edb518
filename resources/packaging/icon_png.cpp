// microdome_icon_png SVG SIZE OUT.png: renders the application icon (an SVG) as a SIZE x SIZE PNG
// for the hicolor icon theme, through Qt's SVG image format plugin (libqt6svg6). Build-time tool of
// cmake/Packaging.cmake.
#include <QCoreApplication>
#include <QImage>
#include <QImageReader>
#include <QSize>

#include <cstdio>

int main(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  if (argc != 4) {
    std::fprintf(stderr, "usage: microdome_icon_png SVG SIZE OUT.png\n");
    return 2;
  }
  const int size = QString::fromLocal8Bit(argv[2]).toInt();
  if (size <= 0 || size > 4096) {
    std::fprintf(stderr, "microdome_icon_png: bad size %s\n", argv[2]);
    return 2;
  }
  QImageReader reader(QString::fromLocal8Bit(argv[1]));
  reader.setScaledSize(QSize(size, size));
  const QImage image = reader.read();
  if (image.isNull()) {
    std::fprintf(stderr, "microdome_icon_png: cannot read %s: %s\n", argv[1], qPrintable(reader.errorString()));
    return 1;
  }
  if (!image.save(QString::fromLocal8Bit(argv[3]), "PNG")) {
    std::fprintf(stderr, "microdome_icon_png: cannot write %s\n", argv[3]);
    return 1;
  }
  return 0;
}
