#pragma once
// File ▸ Export…: the exports of core/export for the open session. The format, the path and one
// field per option are built from core/export/options.hpp (the table `microdome export` parses
// its flags from); fields an export does not use are disabled. The export runs on a worker
// (QtConcurrent) that opens the session read-only, reports progress to the dialog's bar through
// queued calls and stops when Cancel is pressed; the GUI thread never waits on it.
#include <QDialog>
#include <QFutureWatcher>
#include <QStringList>
#include <map>
#include <memory>

#include "core/export/export.hpp"
#include "core/util/progress.hpp"

class QComboBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QWidget;

namespace md::studio {

class ExportDialog : public QDialog {
  Q_OBJECT
public:
  explicit ExportDialog(const QString& sessionDir, QWidget* parent = nullptr);
  ~ExportDialog() override;

  void setFormat(const QString& format);
  void setPath(const QString& path);
  QString path() const;
  // The field of option `name` (a QComboBox, QSpinBox or QDoubleSpinBox), nullptr for an unknown one.
  QWidget* field(const QString& name) const;
  // Sets option `name` in its field from text (as the CLI would read it).
  void setOptionText(const QString& name, const QString& value);
  // The options as the fields say (InputError when a value is out of its limits).
  exporting::ExportOptions options() const;
  bool isRunning() const;
  QString statusText() const;
  QPushButton* exportButton() const { return export_; }
  QPushButton* cancelButton() const { return cancel_; }
  QProgressBar* progressBar() const { return bar_; }

public slots:
  void startExport();
  void cancelExport();
  void reject() override;  // refused while an export runs

signals:
  void exported(const QStringList& files);
  void failed(const QString& message);

private:
  struct Outcome {
    bool ok = false, cancelled = false;
    QString message;
    QStringList files;
  };
  void updateFields();
  void browse();
  void onProgress(double fraction, const QString& text);
  void onFinished();

  QString dir_;
  QComboBox* format_ = nullptr;
  QLineEdit* path_ = nullptr;
  std::map<std::string, QWidget*> fields_;
  std::map<std::string, QLabel*> labels_;
  QProgressBar* bar_ = nullptr;
  QLabel* status_ = nullptr;
  QPushButton* export_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* close_ = nullptr;
  QFutureWatcher<Outcome>* watcher_ = nullptr;
  std::shared_ptr<CancelToken> cancelToken_;
};

}  // namespace md::studio
