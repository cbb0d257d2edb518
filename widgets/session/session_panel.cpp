#include "widgets/session/session_panel.hpp"
#include "widgets/log/core_text.hpp"

#include <QDir>
#include <QEvent>
#include <QHeaderView>
#include <QLabel>
#include <QTabWidget>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <sstream>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::widgets {

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

QString kindText(md::ConditionKind k) {
  switch (k) {
    case md::ConditionKind::Point: return SessionPanel::tr("point");
    case md::ConditionKind::Pattern: return SessionPanel::tr("pattern");
    case md::ConditionKind::AllOn: return SessionPanel::tr("all on");
    case md::ConditionKind::Dark: return SessionPanel::tr("dark");
  }
  return {};
}

QString exposuresText(const std::vector<double>& e) {
  QStringList parts;
  for (double v : e) parts << QLocale().toString(v, 'g', 6);
  return parts.join(QStringLiteral(", "));
}

QString errorText(const md::Error& e) {
  return q(md::formatError(e.where(), e.field(), e.reason()));
}

}  // namespace

std::vector<float> conditionLevels(const md::LightCondition& c, size_t lightCount) {
  std::vector<float> l(lightCount, 0.0f);
  switch (c.kind) {
    case md::ConditionKind::Point:
      if (c.led >= 0 && static_cast<size_t>(c.led) < lightCount) l[static_cast<size_t>(c.led)] = 1.0f;
      break;
    case md::ConditionKind::Pattern:
      for (size_t i = 0; i < std::min(lightCount, c.levels.size()); ++i) l[i] = c.levels[i];
      break;
    case md::ConditionKind::AllOn: std::fill(l.begin(), l.end(), 1.0f); break;
    case md::ConditionKind::Dark: break;
  }
  return l;
}

SessionPanel::SessionPanel(QWidget* parent) : QWidget(parent) {
  header_ = new QLabel(this);
  header_->setWordWrap(true);
  header_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  header_->setObjectName(QStringLiteral("sessionHeader"));
  tabs_ = new QTabWidget(this);
  overview_ = new QLabel(this);
  overview_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  overview_->setWordWrap(true);
  overview_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  overview_->setMargin(6);
  auto makeTree = [this](const char* name, int columns) {
    auto* t = new QTreeWidget(this);
    t->setObjectName(QLatin1String(name));
    t->setColumnCount(columns);
    t->setRootIsDecorated(false);
    t->setUniformRowHeights(true);
    t->setAlternatingRowColors(true);
    t->header()->setStretchLastSection(true);
    return t;
  };
  conditions_ = makeTree("sessionConditions", 6);
  history_ = makeTree("sessionHistory", 4);
  problems_ = makeTree("sessionProblems", 3);
  tabs_->addTab(overview_, QString());
  tabs_->addTab(conditions_, QString());
  tabs_->addTab(history_, QString());
  tabs_->addTab(problems_, QString());
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(2, 2, 2, 2);
  lay->addWidget(header_);
  lay->addWidget(tabs_, 1);

  connect(conditions_, &QTreeWidget::itemActivated, this,
          [this](QTreeWidgetItem* item, int) { emit conditionActivated(item->text(0)); });
  connect(conditions_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item, QTreeWidgetItem*) {
    if (item) emit conditionSelected(item->text(0));
  });

  checker_ = new QFutureWatcher<std::vector<md::SessionProblem>>(this);
  connect(checker_, &QFutureWatcher<std::vector<md::SessionProblem>>::finished, this, [this] {
    problems_->clear();
    if (!session_) return;
    const std::vector<md::SessionProblem> found = checker_->result();
    for (const auto& p : found) {
      auto* it = new QTreeWidgetItem(problems_, {q(p.file), q(p.field), coreText(p.reason)});
      it->setToolTip(2, q(p.reason));
    }
    for (int c = 0; c < 2; ++c) problems_->resizeColumnToContents(c);
    if (!found.empty())
      md::log::warning("studio.session", session_->dir().string() + ": " + std::to_string(found.size()) +
                                             " problem(s) found; see the session panel");
    retranslate();
    emit checkFinished(static_cast<int>(found.size()));
  });
  retranslate();
  fill();
}

SessionPanel::~SessionPanel() {
  checker_->disconnect(this);
  checker_->waitForFinished();
}

bool SessionPanel::openFolder(const QString& dir) {
  try {
    auto s = std::make_shared<md::Session>(md::Session::open(dir.toStdString(), md::Session::Mode::ReadOnly));
    lastError_.clear();
    setSession(std::move(s));
    emit sessionOpened(dir);
    return true;
  } catch (const md::Error& e) {
    lastError_ = errorText(e);
  } catch (const std::exception& e) {
    lastError_ = dir + QStringLiteral(": ") + QString::fromLocal8Bit(e.what());
  }
  md::log::error("studio.session", lastError_.toStdString());
  clear();
  header_->setText(tr("Could not open the session: %1").arg(lastError_));
  emit openFailed(dir, lastError_);
  return false;
}

void SessionPanel::setSession(std::shared_ptr<const md::Session> session) {
  session_ = std::move(session);
  fill();
  startCheck();
}

void SessionPanel::clear() {
  session_.reset();
  fill();
}

void SessionPanel::refresh() {
  fill();
  startCheck();
}

int SessionPanel::conditionCount() const { return conditions_->topLevelItemCount(); }
int SessionPanel::historyCount() const { return history_->topLevelItemCount(); }
int SessionPanel::problemCount() const { return problems_->topLevelItemCount(); }
bool SessionPanel::isChecking() const { return checker_->isRunning(); }

void SessionPanel::startCheck() {
  problems_->clear();
  if (!session_) return;
  // The worker opens its own read-only Session: nothing the GUI thread does to `session_` (edits
  // through the studio) can race with the check.
  const std::filesystem::path dir = session_->dir();
  checker_->setFuture(QtConcurrent::run([dir]() -> std::vector<md::SessionProblem> {
    try {
      return md::Session::open(dir, md::Session::Mode::ReadOnly).check();
    } catch (const md::Error& e) {
      return {{"session.json", e.field(), e.reason()}};
    } catch (const std::exception& e) {
      return {{"", "", e.what()}};
    }
  }));
}

void SessionPanel::fill() {
  conditions_->clear();
  history_->clear();
  problems_->clear();
  if (!session_) {
    if (lastError_.isEmpty()) header_->setText(tr("No session open."));
    overview_->clear();
    retranslate();
    return;
  }
  const md::Session& s = *session_;
  const md::Json& sample = s.sample();
  const QString name = sample.contains("name") && sample["name"].is_string() ? q(sample["name"].get<std::string>()) : QString();
  const QString description =
      sample.contains("description") && sample["description"].is_string() ? q(sample["description"].get<std::string>()) : QString();
  header_->setText(tr("<b>%1</b> — %2%3")
                       .arg(name.isEmpty() ? tr("(unnamed sample)") : name.toHtmlEscaped(),
                            QDir::toNativeSeparators(q(s.dir().string())).toHtmlEscaped(),
                            s.mode() == md::Session::Mode::ReadOnly ? tr(" (read-only)") : QString()));

  const md::Rig& rig = s.rig();
  const md::CameraModel& cam = rig.camera;
  QString ov;
  ov += QStringLiteral("<table>");
  auto row = [&ov](const QString& k, const QString& v) {
    ov += QStringLiteral("<tr><td><b>%1</b>&nbsp;&nbsp;</td><td>%2</td></tr>").arg(k, v.toHtmlEscaped());
  };
  row(tr("Sample"), name.isEmpty() ? tr("(unnamed)") : name);
  if (!description.isEmpty()) row(tr("Description"), description);
  row(tr("Schema version"), QString::number(s.document().value("schema_version", 0)));
  row(tr("Rig"), q(rig.name));
  row(tr("LEDs"), rig.light_model == md::LightModel::Point ? tr("%1 point lights").arg(rig.lights.size())
                                                           : tr("%1 directional lights").arg(rig.lights.size()));
  row(tr("Camera"), tr("%1 x %2 px, %3 µm per pixel on the sample, %4x magnification, %5 bit")
                        .arg(cam.width)
                        .arg(cam.height)
                        .arg(QLocale().toString(cam.pixel_pitch_um, 'g', 4))
                        .arg(QLocale().toString(cam.magnification, 'g', 4))
                        .arg(cam.bit_depth));
  row(tr("Conditions"), QString::number(s.plan().conditions.size()));
  row(tr("Ground truth"), s.hasGroundTruth() ? tr("yes (simulated session)") : tr("no"));
  ov += QStringLiteral("</table>");
  overview_->setText(ov);

  for (const md::LightCondition& c : s.plan().conditions) {
    QString light;
    if (c.kind == md::ConditionKind::Point) light = tr("LED %1").arg(c.led);
    if (c.kind == md::ConditionKind::Pattern) light = q(c.pattern);
    const bool hdr = s.hasHdr(c.id);
    auto* it = new QTreeWidgetItem(conditions_, {q(c.id), kindText(c.kind), light, QLocale().toString(c.time_s, 'f', 1),
                                                 exposuresText(s.plan().exposuresFor(c)), hdr ? tr("yes") : tr("no")});
    it->setData(0, Qt::UserRole, static_cast<int>(c.kind));
  }
  for (const md::HistoryEntry& h : s.history()) {
    const QString params = q(h.parameters.dump());
    auto* it = new QTreeWidgetItem(history_, {q(h.step), q(h.time_utc), q(h.program_version), params});
    it->setToolTip(3, q(h.parameters.dump(2)));
  }
  for (auto* t : {conditions_, history_})
    for (int c = 0; c + 1 < t->columnCount(); ++c) t->resizeColumnToContents(c);
  retranslate();
}

void SessionPanel::retranslate() {
  tabs_->setTabText(0, tr("Overview"));
  tabs_->setTabText(1, tr("Conditions (%1)").arg(conditions_->topLevelItemCount()));
  tabs_->setTabText(2, tr("History (%1)").arg(history_->topLevelItemCount()));
  tabs_->setTabText(3, tr("Problems (%1)").arg(problems_->topLevelItemCount()));
  conditions_->setHeaderLabels({tr("Condition"), tr("Kind"), tr("Light"), tr("Time (s)"), tr("Exposures (µs)"), tr("HDR")});
  history_->setHeaderLabels({tr("Step"), tr("Time (UTC)"), tr("Version"), tr("Parameters")});
  problems_->setHeaderLabels({tr("File"), tr("Field"), tr("Reason")});
}

void SessionPanel::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) fill();
  QWidget::changeEvent(e);
}

}  // namespace md::widgets
