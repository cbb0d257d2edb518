#pragma once
// The core's fixed texts in the interface's language: core/ speaks English (its errors, progress
// texts, a fit's stop reason, a session check's problems), and the studio shows some of them as
// they are. coreText() looks a text up among the known ones (whole texts, with their numbers as
// placeholders), translates it with the installed translators (context "md::CoreText") and writes
// its numbers in the locale's format; a text it does not know comes back unchanged.
#include <QLocale>
#include <QString>

namespace md::widgets {

QString coreText(const QString& english, const QLocale& locale = QLocale());
inline QString coreText(const std::string& english, const QLocale& locale = QLocale()) {
  return coreText(QString::fromStdString(english), locale);
}

}  // namespace md::widgets
