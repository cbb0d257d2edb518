#pragma once
// LogPanel: the studio's view of md::log (core/util/log.hpp). It subscribes a sink on construction
// and removes it on destruction. md::log calls sinks on the thread that logged, so the sink only
// copies the message and queues it to the panel's (GUI) thread; the model is touched on the GUI
// thread only.
#include <QAbstractTableModel>
#include <QDateTime>
#include <QSortFilterProxyModel>
#include <QWidget>
#include <deque>

#include "core/util/log.hpp"

class QComboBox;
class QLineEdit;
class QTableView;
class QLabel;

namespace md::widgets {

struct LogEntry {
  QDateTime time;
  md::log::Level level = md::log::Level::Info;
  QString module;
  QString message;
};

// The messages, oldest first, at most `capacity` (the oldest are dropped).
class LogModel : public QAbstractTableModel {
  Q_OBJECT
public:
  enum Column { TimeColumn, LevelColumn, ModuleColumn, MessageColumn, ColumnCount };
  static constexpr int kLevelRole = Qt::UserRole + 1;

  explicit LogModel(int capacity = 5000, QObject* parent = nullptr);
  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;
  QVariant headerData(int section, Qt::Orientation o, int role) const override;

  void append(LogEntry e);
  void clear();
  const LogEntry& entry(int row) const { return entries_[static_cast<size_t>(row)]; }
  int capacity() const { return capacity_; }

private:
  std::deque<LogEntry> entries_;
  int capacity_;
};

// Shows rows at or above a level whose module or message contains a text.
class LogFilterModel : public QSortFilterProxyModel {
  Q_OBJECT
public:
  using QSortFilterProxyModel::QSortFilterProxyModel;
  void setMinimumLevel(md::log::Level level);
  md::log::Level minimumLevel() const { return minimum_; }
  void setText(const QString& text);

protected:
  bool filterAcceptsRow(int row, const QModelIndex& parent) const override;

private:
  md::log::Level minimum_ = md::log::Level::Debug;
  QString text_;
};

class LogPanel : public QWidget {
  Q_OBJECT
public:
  explicit LogPanel(QWidget* parent = nullptr);
  ~LogPanel() override;

  LogModel* model() const { return model_; }
  QTableView* table() const { return table_; }
  LogFilterModel* filterModel() const { return filter_; }
  int warningCount() const { return warnings_; }
  int errorCount() const { return errors_; }
  // Rows shown with the current filter.
  int visibleRowCount() const;
  void setMinimumLevel(md::log::Level level);

public slots:
  void clear();
  // Appends a message (GUI thread). The md::log sink calls this through a queued invocation.
  void append(const md::widgets::LogEntry& entry);

signals:
  void messageAdded(int level, const QString& module, const QString& message);
  void countsChanged(int warnings, int errors);

protected:
  void changeEvent(QEvent* e) override;

private:
  void retranslate();
  void updateCounts();

  LogModel* model_;
  LogFilterModel* filter_;
  QTableView* table_;
  QComboBox* levelCombo_;
  QLineEdit* search_;
  QLabel* counts_;
  int sinkId_ = 0;
  int warnings_ = 0;
  int errors_ = 0;
};

}  // namespace md::widgets

Q_DECLARE_METATYPE(md::widgets::LogEntry)
