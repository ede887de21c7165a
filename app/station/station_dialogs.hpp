#pragma once

// The questions the station asks the operator (a confirmation before what cannot be undone, a
// note's or a withdrawal's text), as functions: the window asks with Qt's dialogs, a test
// answers them itself.

#include <QString>
#include <functional>
#include <optional>

class QWidget;

namespace hsc::app::station {

struct StationDialogs {
  /// Yes (true) or no to `question`; the default answer is no.
  std::function<bool(QWidget* parent, const QString& title, const QString& question)> confirm;
  /// A line of text, or nothing when the operator cancels.
  std::function<std::optional<QString>(QWidget* parent, const QString& title, const QString& label)>
      ask_text;
};

/// Qt's message box and input dialog.
StationDialogs QtDialogs();

}  // namespace hsc::app::station
