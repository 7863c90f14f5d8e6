#pragma once
// A QWidget that hosts a plain vtkRenderWindow in its own native child window.
//
// Debian's QVTKOpenGLNativeWidget is built against Qt 5, so VTK owns its OpenGL context here:
// the widget is a native window that Qt never paints (paintEngine() is null), VTK is given its
// X window id before the first render, and Qt input events are translated for a
// vtkGenericRenderWindowInteractor. Renders are coalesced: RequestRender() schedules one
// render on the next event-loop turn however often it is called.

#include <vtkSmartPointer.h>

#include <QImage>
#include <QWidget>

class vtkRenderer;
class vtkRenderWindow;
class vtkGenericRenderWindowInteractor;
class QTimer;

namespace boresight::ui {

class VtkViewWidget : public QWidget {
  Q_OBJECT

 public:
  explicit VtkViewWidget(QWidget* parent = nullptr);
  ~VtkViewWidget() override;

  vtkRenderer* renderer() const;
  vtkRenderWindow* renderWindow() const;
  vtkGenericRenderWindowInteractor* interactor() const;

  // Schedules one render (coalesced). Safe before the widget is shown.
  void RequestRender();
  // Renders now if the native window exists; returns false when it does not yet.
  bool RenderNow();
  // Renders and reads the framebuffer back (RGB). Null image if the widget is not shown.
  QImage GrabFramebuffer();
  // Milliseconds the last RenderNow() took.
  double last_render_ms() const { return last_render_ms_; }
  // The widget's size in device pixels (the render window's).
  QSize PixelSize() const;
  // Number of completed renders (tests wait on it).
  int render_count() const { return render_count_; }

  QPaintEngine* paintEngine() const override { return nullptr; }
  QSize sizeHint() const override { return QSize(640, 480); }

 signals:
  // A left click without drag, in widget pixels (origin top-left).
  void clicked(const QPoint& position, Qt::KeyboardModifiers modifiers);
  void rendered();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void showEvent(QShowEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  bool event(QEvent* event) override;

 private:
  bool EnsureWindowAttached();
  void SetEventPosition(const QPoint& pos, Qt::KeyboardModifiers modifiers);

  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkRenderWindow> render_window_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  QTimer* render_timer_ = nullptr;
  bool window_attached_ = false;
  QPoint press_position_;
  bool press_moved_ = false;
  double last_render_ms_ = 0.0;
  int render_count_ = 0;
};

}  // namespace boresight::ui
