#include "ui/view3d/vtk_view_widget.h"

#include <qguiapplication_platform.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <QElapsedTimer>
#include <QGuiApplication>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QTimer>
#include <QWheelEvent>
#include <algorithm>
#include <cstring>

namespace boresight::ui {

VtkViewWidget::VtkViewWidget(QWidget* parent) : QWidget(parent) {
  setAttribute(Qt::WA_NativeWindow);
  setAttribute(Qt::WA_PaintOnScreen);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setAttribute(Qt::WA_NoSystemBackground);
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  setMinimumSize(160, 120);

  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0.11, 0.12, 0.14);
  renderer_->SetBackground2(0.25, 0.27, 0.31);
  renderer_->GradientBackgroundOn();
  render_window_ = vtkSmartPointer<vtkRenderWindow>::New();
  render_window_->AddRenderer(renderer_);
  render_window_->SetMultiSamples(0);
  interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(render_window_);
  auto style = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();
  interactor_->SetInteractorStyle(style);
  interactor_->EnableRenderOn();

  render_timer_ = new QTimer(this);
  render_timer_->setSingleShot(true);
  render_timer_->setInterval(0);
  connect(render_timer_, &QTimer::timeout, this, [this] { RenderNow(); });
}

VtkViewWidget::~VtkViewWidget() {
  // VTK must release its context while the native window still exists.
  if (window_attached_) render_window_->Finalize();
}

vtkRenderer* VtkViewWidget::renderer() const { return renderer_; }
vtkRenderWindow* VtkViewWidget::renderWindow() const { return render_window_; }
vtkGenericRenderWindowInteractor* VtkViewWidget::interactor() const { return interactor_; }

QSize VtkViewWidget::PixelSize() const {
  const double ratio = devicePixelRatioF();
  return QSize(std::max(1, static_cast<int>(width() * ratio)),
               std::max(1, static_cast<int>(height() * ratio)));
}

bool VtkViewWidget::EnsureWindowAttached() {
  if (window_attached_) return true;
  if (!isVisible()) return false;
  const WId id = winId();
  if (id == 0) return false;
  // Share Qt's X connection so VTK talks to the same display as the window it draws in.
  if (auto* x11 = qGuiApp->nativeInterface<QNativeInterface::QX11Application>()) {
    render_window_->SetDisplayId(x11->display());
  }
  render_window_->SetWindowId(reinterpret_cast<void*>(id));
  const QSize size = PixelSize();
  render_window_->SetSize(size.width(), size.height());
  interactor_->SetSize(size.width(), size.height());
  interactor_->Initialize();
  window_attached_ = true;
  return true;
}

void VtkViewWidget::RequestRender() {
  if (!render_timer_->isActive()) render_timer_->start();
}

bool VtkViewWidget::RenderNow() {
  if (!EnsureWindowAttached()) return false;
  QElapsedTimer timer;
  timer.start();
  const QSize size = PixelSize();
  const int* current = render_window_->GetSize();
  if (current[0] != size.width() || current[1] != size.height()) {
    render_window_->SetSize(size.width(), size.height());
    interactor_->SetSize(size.width(), size.height());
  }
  render_window_->Render();
  last_render_ms_ = timer.nsecsElapsed() * 1e-6;
  ++render_count_;
  emit rendered();
  return true;
}

QImage VtkViewWidget::GrabFramebuffer() {
  if (!RenderNow()) return QImage();
  auto grabber = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grabber->SetInput(render_window_);
  grabber->SetInputBufferTypeToRGB();
  grabber->ReadFrontBufferOff();
  grabber->ShouldRerenderOn();
  grabber->Update();
  vtkImageData* data = grabber->GetOutput();
  int dims[3] = {0, 0, 0};
  data->GetDimensions(dims);
  const int w = dims[0];
  const int h = dims[1];
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(data->GetPointData()->GetScalars());
  if (w <= 0 || h <= 0 || scalars == nullptr || scalars->GetNumberOfComponents() != 3) {
    return QImage();
  }
  QImage image(w, h, QImage::Format_RGB888);
  const unsigned char* src = scalars->GetPointer(0);
  for (int y = 0; y < h; ++y) {
    // VTK rows start at the bottom.
    std::memcpy(image.scanLine(h - 1 - y), src + static_cast<size_t>(y) * w * 3,
                static_cast<size_t>(w) * 3);
  }
  return image;
}

void VtkViewWidget::paintEvent(QPaintEvent*) { RenderNow(); }

void VtkViewWidget::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  if (window_attached_) {
    const QSize size = PixelSize();
    render_window_->SetSize(size.width(), size.height());
    interactor_->SetSize(size.width(), size.height());
  }
  RequestRender();
}

void VtkViewWidget::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  RequestRender();
}

bool VtkViewWidget::event(QEvent* event) {
  // Qt may recreate the native window (reparenting, screen change): re-attach then.
  if (event->type() == QEvent::WinIdChange && window_attached_) {
    render_window_->Finalize();
    window_attached_ = false;
    RequestRender();
  }
  return QWidget::event(event);
}

void VtkViewWidget::SetEventPosition(const QPoint& pos, Qt::KeyboardModifiers modifiers) {
  const double ratio = devicePixelRatioF();
  interactor_->SetEventInformationFlipY(
      static_cast<int>(pos.x() * ratio), static_cast<int>(pos.y() * ratio),
      (modifiers & Qt::ControlModifier) ? 1 : 0, (modifiers & Qt::ShiftModifier) ? 1 : 0);
}

void VtkViewWidget::mousePressEvent(QMouseEvent* event) {
  if (!EnsureWindowAttached()) return;
  setFocus();
  press_position_ = event->position().toPoint();
  press_moved_ = false;
  SetEventPosition(event->position().toPoint(), event->modifiers());
  switch (event->button()) {
    case Qt::LeftButton:
      interactor_->LeftButtonPressEvent();
      break;
    case Qt::MiddleButton:
      interactor_->MiddleButtonPressEvent();
      break;
    case Qt::RightButton:
      interactor_->RightButtonPressEvent();
      break;
    default:
      break;
  }
}

void VtkViewWidget::mouseReleaseEvent(QMouseEvent* event) {
  if (!EnsureWindowAttached()) return;
  SetEventPosition(event->position().toPoint(), event->modifiers());
  switch (event->button()) {
    case Qt::LeftButton:
      interactor_->LeftButtonReleaseEvent();
      if (!press_moved_) emit clicked(event->position().toPoint(), event->modifiers());
      break;
    case Qt::MiddleButton:
      interactor_->MiddleButtonReleaseEvent();
      break;
    case Qt::RightButton:
      interactor_->RightButtonReleaseEvent();
      break;
    default:
      break;
  }
}

void VtkViewWidget::mouseMoveEvent(QMouseEvent* event) {
  if (!EnsureWindowAttached()) return;
  if ((event->position().toPoint() - press_position_).manhattanLength() > 4) press_moved_ = true;
  SetEventPosition(event->position().toPoint(), event->modifiers());
  interactor_->MouseMoveEvent();
}

void VtkViewWidget::wheelEvent(QWheelEvent* event) {
  if (!EnsureWindowAttached()) return;
  SetEventPosition(event->position().toPoint(), event->modifiers());
  if (event->angleDelta().y() > 0) {
    interactor_->MouseWheelForwardEvent();
  } else if (event->angleDelta().y() < 0) {
    interactor_->MouseWheelBackwardEvent();
  }
}

void VtkViewWidget::keyPressEvent(QKeyEvent* event) {
  if (!EnsureWindowAttached()) return;
  // Only the camera reset key is forwarded; VTK's other keys (quit, wireframe) would surprise.
  if (event->key() == Qt::Key_R) {
    renderer_->ResetCamera();
    RequestRender();
    return;
  }
  QWidget::keyPressEvent(event);
}

}  // namespace boresight::ui
