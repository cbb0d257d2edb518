#include "widgets/log/log_panel.hpp"

#include <QApplication>
#include <QComboBox>
#include <QEvent>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QScrollBar>
#include <QStyle>
#include <QTableView>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>

namespace md::widgets {

namespace {
QString levelText(md::log::Level l) {
  switch (l) {
    case md::log::Level::Debug: return LogPanel::tr("Debug");
    case md::log::Level::Info: return LogPanel::tr("Info");
    case md::log::Level::Warning: return LogPanel::tr("Warning");
    case md::log::Level::Error: return LogPanel::tr("Error");
  }
  return {};
}
}  // namespace

// ---------------- LogModel ----------------

LogModel::LogModel(int capacity, QObject* parent) : QAbstractTableModel(parent), capacity_(std::max(1, capacity)) {}

int LogModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(entries_.size());
}

int LogModel::columnCount(const QModelIndex& parent) const { return parent.isValid() ? 0 : ColumnCount; }

QVariant LogModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() >= rowCount()) return {};
  const LogEntry& e = entry(index.row());
  if (role == kLevelRole) return static_cast<int>(e.level);
  if (role == Qt::DisplayRole) {
    switch (index.column()) {
      case TimeColumn: return e.time.toString(QStringLiteral("HH:mm:ss.zzz"));
      case LevelColumn: return levelText(e.level);
      case ModuleColumn: return e.module;
      case MessageColumn: return e.message;
      default: return {};
    }
  }
  if (role == Qt::ToolTipRole && index.column() == MessageColumn) return e.message;
  if (role == Qt::DecorationRole && index.column() == LevelColumn) {
    QStyle* st = QApplication::style();
    switch (e.level) {
      case md::log::Level::Warning: return st->standardIcon(QStyle::SP_MessageBoxWarning);
      case md::log::Level::Error: return st->standardIcon(QStyle::SP_MessageBoxCritical);
      case md::log::Level::Info: return st->standardIcon(QStyle::SP_MessageBoxInformation);
      default: return {};
    }
  }
  if (role == Qt::ForegroundRole) {
    if (e.level == md::log::Level::Error) return QColor(200, 30, 30);
    if (e.level == md::log::Level::Warning) return QColor(170, 100, 0);
    if (e.level == md::log::Level::Debug) return QColor(120, 120, 120);
  }
  return {};
}

QVariant LogModel::headerData(int section, Qt::Orientation o, int role) const {
  if (o != Qt::Horizontal || role != Qt::DisplayRole) return {};
  switch (section) {
    case TimeColumn: return LogPanel::tr("Time");
    case LevelColumn: return LogPanel::tr("Level");
    case ModuleColumn: return LogPanel::tr("Module");
    case MessageColumn: return LogPanel::tr("Message");
    default: return {};
  }
}

void LogModel::append(LogEntry e) {
  if (static_cast<int>(entries_.size()) >= capacity_) {
    beginRemoveRows({}, 0, 0);
    entries_.pop_front();
    endRemoveRows();
  }
  const int row = static_cast<int>(entries_.size());
  beginInsertRows({}, row, row);
  entries_.push_back(std::move(e));
  endInsertRows();
}

void LogModel::clear() {
  beginResetModel();
  entries_.clear();
  endResetModel();
}

// ---------------- LogFilterModel ----------------

void LogFilterModel::setMinimumLevel(md::log::Level level) {
  minimum_ = level;
  invalidateFilter();
}

void LogFilterModel::setText(const QString& text) {
  text_ = text;
  invalidateFilter();
}

bool LogFilterModel::filterAcceptsRow(int row, const QModelIndex& parent) const {
  const QModelIndex idx = sourceModel()->index(row, 0, parent);
  if (sourceModel()->data(idx, LogModel::kLevelRole).toInt() < static_cast<int>(minimum_)) return false;
  if (text_.isEmpty()) return true;
  const QString module = sourceModel()->index(row, LogModel::ModuleColumn, parent).data().toString();
  const QString message = sourceModel()->index(row, LogModel::MessageColumn, parent).data().toString();
  return module.contains(text_, Qt::CaseInsensitive) || message.contains(text_, Qt::CaseInsensitive);
}

// ---------------- LogPanel ----------------

LogPanel::LogPanel(QWidget* parent) : QWidget(parent) {
  qRegisterMetaType<md::widgets::LogEntry>();
  model_ = new LogModel(5000, this);
  filter_ = new LogFilterModel(this);
  filter_->setSourceModel(model_);

  table_ = new QTableView(this);
  table_->setModel(filter_);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setWordWrap(false);
  table_->verticalHeader()->hide();
  table_->verticalHeader()->setDefaultSectionSize(table_->fontMetrics().height() + 4);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->horizontalHeader()->setSectionResizeMode(LogModel::TimeColumn, QHeaderView::ResizeToContents);
  // the Level column is as wide as its longest word beside the icon (set in retranslate())
  table_->horizontalHeader()->setSectionResizeMode(LogModel::LevelColumn, QHeaderView::Fixed);
  table_->horizontalHeader()->setSectionResizeMode(LogModel::ModuleColumn, QHeaderView::ResizeToContents);
  table_->setObjectName(QStringLiteral("logTable"));

  levelCombo_ = new QComboBox(this);
  levelCombo_->setObjectName(QStringLiteral("logLevel"));
  for (int i = 0; i < 4; ++i) levelCombo_->addItem(QString(), i);
  search_ = new QLineEdit(this);
  search_->setClearButtonEnabled(true);
  counts_ = new QLabel(this);
  auto* clearButton = new QToolButton(this);
  clearButton->setObjectName(QStringLiteral("logClear"));
  clearButton->setIcon(style()->standardIcon(QStyle::SP_DialogResetButton));
  connect(clearButton, &QToolButton::clicked, this, &LogPanel::clear);

  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(0, 0, 0, 0);
  bar->addWidget(levelCombo_);
  bar->addWidget(search_, 1);
  bar->addWidget(counts_);
  bar->addWidget(clearButton);
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(2, 2, 2, 2);
  lay->addLayout(bar);
  lay->addWidget(table_, 1);

  connect(levelCombo_, &QComboBox::currentIndexChanged, this, [this](int i) {
    filter_->setMinimumLevel(static_cast<md::log::Level>(levelCombo_->itemData(i).toInt()));
  });
  connect(search_, &QLineEdit::textChanged, filter_, &LogFilterModel::setText);
  levelCombo_->setCurrentIndex(static_cast<int>(md::log::Level::Info));
  filter_->setMinimumLevel(md::log::Level::Info);
  retranslate();
  updateCounts();

  // The sink may run on any thread: copy the message and queue it to this object's thread.
  // removeSink() in the destructor waits for a running sink call (md::log holds its lock while
  // calling sinks), and queued calls to a deleted QObject are dropped by Qt.
  sinkId_ = md::log::addSink([this](md::log::Level level, const std::string& module, const std::string& message) {
    LogEntry e{QDateTime::currentDateTime(), level, QString::fromStdString(module), QString::fromStdString(message)};
    QMetaObject::invokeMethod(this, [this, e = std::move(e)] { append(e); }, Qt::QueuedConnection);
  });
}

LogPanel::~LogPanel() { md::log::removeSink(sinkId_); }

int LogPanel::visibleRowCount() const { return filter_->rowCount(); }

void LogPanel::setMinimumLevel(md::log::Level level) { levelCombo_->setCurrentIndex(static_cast<int>(level)); }

void LogPanel::clear() {
  model_->clear();
  warnings_ = errors_ = 0;
  updateCounts();
}

void LogPanel::append(const LogEntry& entry) {
  // Follow new messages unless the person scrolled up to read older ones.
  const QScrollBar* sb = table_->verticalScrollBar();
  const bool atBottom = sb->value() >= sb->maximum();
  model_->append(entry);
  if (entry.level == md::log::Level::Warning) ++warnings_;
  if (entry.level == md::log::Level::Error) ++errors_;
  if (atBottom) table_->scrollToBottom();
  updateCounts();
  emit messageAdded(static_cast<int>(entry.level), entry.module, entry.message);
}

void LogPanel::updateCounts() {
  counts_->setText(tr("%n warning(s)", "", warnings_) + QStringLiteral(", ") + tr("%n error(s)", "", errors_));
  emit countsChanged(warnings_, errors_);
}

void LogPanel::retranslate() {
  levelCombo_->setItemText(0, tr("All messages"));
  levelCombo_->setItemText(1, tr("Info and above"));
  levelCombo_->setItemText(2, tr("Warnings and errors"));
  levelCombo_->setItemText(3, tr("Errors only"));
  search_->setPlaceholderText(tr("Filter by module or text"));
  const QFontMetrics fm(table_->font());
  int text = QFontMetrics(table_->horizontalHeader()->font()).horizontalAdvance(LogPanel::tr("Level"));
  for (auto l : {md::log::Level::Debug, md::log::Level::Info, md::log::Level::Warning, md::log::Level::Error})
    text = std::max(text, fm.horizontalAdvance(levelText(l)));
  const int icon = table_->style()->pixelMetric(QStyle::PM_SmallIconSize, nullptr, table_);
  const int margin = table_->style()->pixelMetric(QStyle::PM_FocusFrameHMargin, nullptr, table_) + 1;
  table_->horizontalHeader()->resizeSection(LogModel::LevelColumn, text + icon + 4 * margin + 8);
  updateCounts();
}

void LogPanel::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::widgets
