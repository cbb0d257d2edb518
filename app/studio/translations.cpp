#include "app/studio/translations.hpp"

#include <QCoreApplication>
#include <QDir>
#include <QLibraryInfo>
#include <QLocale>
#include <QPointer>
#include <QTranslator>
#include <vector>

namespace md::studio {

namespace {
std::vector<QPointer<QTranslator>>& installed() {
  static std::vector<QPointer<QTranslator>> t;
  return t;
}
}  // namespace

QString chooseLanguage(const QStringList& args) {
  for (qsizetype i = 0; i < args.size(); ++i) {
    if (args[i] == QLatin1String("--lang") && i + 1 < args.size()) return args[i + 1];
    if (args[i].startsWith(QLatin1String("--lang="))) return args[i].mid(7);
  }
  const QString sys = QLocale::system().name();  // "de_DE"
  const QString lang = sys.section(QLatin1Char('_'), 0, 0);
  return lang.isEmpty() || lang == QLatin1String("C") ? QStringLiteral("en") : lang;
}

void removeTranslations() {
  for (auto& t : installed())
    if (t) {
      QCoreApplication::removeTranslator(t);
      delete t;
    }
  installed().clear();
  QLocale::setDefault(QLocale::system());
}

bool installTranslations(const QString& lang) {
  removeTranslations();
  auto* app = QCoreApplication::instance();
  // Qt's own strings first; ours are installed last and so are searched first.
  auto* qt = new QTranslator(app);
  if (qt->load(QLocale(lang), QStringLiteral("qtbase"), QStringLiteral("_"),
               QLibraryInfo::path(QLibraryInfo::TranslationsPath))) {
    QCoreApplication::installTranslator(qt);
    installed().push_back(qt);
  } else {
    delete qt;
  }
  auto* ours = new QTranslator(app);
  if (ours->load(QStringLiteral(":/i18n/microdome_%1.qm").arg(lang))) {
    QCoreApplication::installTranslator(ours);
    installed().push_back(ours);
    QLocale::setDefault(QLocale(lang));  // numbers in the interface's language (1,5 in German)
    return true;
  }
  delete ours;
  if (lang == QLatin1String("en")) QLocale::setDefault(QLocale(QLocale::English, QLocale::UnitedStates));
  return lang == QLatin1String("en");
}

QStringList availableLanguages() {
  QStringList out;
  for (const QString& f : QDir(QStringLiteral(":/i18n")).entryList({QStringLiteral("microdome_*.qm")}, QDir::Files))
    out << f.mid(10, f.size() - 13);
  out.sort();
  return out;
}

}  // namespace md::studio
