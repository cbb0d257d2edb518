#include "widgets/log/core_text.hpp"

#include <QCoreApplication>
#include <QRegularExpression>

namespace md::widgets {

namespace {

// A known text: its pattern (numbers captured) and its English form with %1, %2, ... for them.
struct Known {
  const char* pattern;
  const char* text;
};

// The texts lupdate reads (QT_TRANSLATE_NOOP) and coreText matches.
const Known kKnown[] = {
    // a fit's stop reason (FitReport::stopped_because)
    {R"(cross-validation error rose at iteration (\d+))", QT_TRANSLATE_NOOP("md::CoreText", "cross-validation error rose at iteration %1")},
    {R"(reached the iteration limit)", QT_TRANSLATE_NOOP("md::CoreText", "reached the iteration limit")},
    // progress of the fit, the normals and the height
    {R"(reading and initialising: tile (\d+) of (\d+))", QT_TRANSLATE_NOOP("md::CoreText", "reading and initialising: tile %1 of %2")},
    {R"(choosing K: trying K = (\d+))", QT_TRANSLATE_NOOP("md::CoreText", "choosing K: trying K = %1")},
    {R"(choosing K: looking for small materials)", QT_TRANSLATE_NOOP("md::CoreText", "choosing K: looking for small materials")},
    {R"(deciding whether to model stray light)", QT_TRANSLATE_NOOP("md::CoreText", "deciding whether to model stray light")},
    {R"(iteration (\d+): tile (\d+) of (\d+))", QT_TRANSLATE_NOOP("md::CoreText", "iteration %1: tile %2 of %3")},
    {R"(fit done)", QT_TRANSLATE_NOOP("md::CoreText", "fit done")},
    {R"(SH normals: rows (\d+) of (\d+))", QT_TRANSLATE_NOOP("md::CoreText", "SH normals: rows %1 of %2")},
    {R"(SH normals: done)", QT_TRANSLATE_NOOP("md::CoreText", "SH normals: done")},
    {R"(photometric stereo: rows (\d+) of (\d+))", QT_TRANSLATE_NOOP("md::CoreText", "photometric stereo: rows %1 of %2")},
    {R"(poisson \(dct\))", QT_TRANSLATE_NOOP("md::CoreText", "Poisson solve (DCT)")},
    {R"(bilateral re-weighting)", QT_TRANSLATE_NOOP("md::CoreText", "bilateral re-weighting")},
    {R"(masked solve)", QT_TRANSLATE_NOOP("md::CoreText", "masked solve")},
    {R"(done)", QT_TRANSLATE_NOOP("md::CoreText", "done")},
    {R"(cancelled; the session is valid)", QT_TRANSLATE_NOOP("md::CoreText", "cancelled; the session is valid")},
    {R"(operation cancelled)", QT_TRANSLATE_NOOP("md::CoreText", "operation cancelled")},
    // a session check's problems (Session::check)
    {R"(last entry incomplete \(interrupted write\); ignored)", QT_TRANSLATE_NOOP("md::CoreText", "last entry incomplete (interrupted write); ignored")},
    {R"(missing: the record of the frames and HDR images written is lost, so none can be checked)",
     QT_TRANSLATE_NOOP("md::CoreText", "missing: the record of the frames and HDR images written is lost, so none can be checked")},
    {R"(the journal records this frame but the file is missing)", QT_TRANSLATE_NOOP("md::CoreText", "the journal records this frame but the file is missing")},
    {R"(the journal records this HDR image but the file is missing)", QT_TRANSLATE_NOOP("md::CoreText", "the journal records this HDR image but the file is missing")},
    {R"(temporary file left by an interrupted write \(safe to delete\))", QT_TRANSLATE_NOOP("md::CoreText", "temporary file left by an interrupted write (safe to delete)")},
    {R"(file not found)", QT_TRANSLATE_NOOP("md::CoreText", "file not found")},
    {R"(image is (\d+)x(\d+) but the camera is (\d+)x(\d+))", QT_TRANSLATE_NOOP("md::CoreText", "image is %1 x %2 but the camera is %3 x %4")},
};

}  // namespace

QString coreText(const QString& english, const QLocale& locale) {
  const QString t = english.trimmed();
  for (const Known& k : kKnown) {
    const QRegularExpression re(QRegularExpression::anchoredPattern(QString::fromLatin1(k.pattern)));
    const QRegularExpressionMatch m = re.match(t);
    if (!m.hasMatch()) continue;
    QString out = QCoreApplication::translate("md::CoreText", k.text);
    for (int i = 1; i <= m.lastCapturedIndex(); ++i) {
      const QString v = m.captured(i);
      bool isInt = false;
      const qlonglong n = v.toLongLong(&isInt);
      bool isReal = false;
      const double d = isInt ? 0.0 : v.toDouble(&isReal);
      // integers as they are (no group separators in counts like "tile 12 of 1024")
      out = out.arg(isInt ? QString::number(n) : isReal ? locale.toString(d, 'f', v.size() - v.indexOf(u'.') - 1) : v);
    }
    return out;
  }
  return english;
}

}  // namespace md::widgets
