#include "ui/view3d/splat_cloud_prop.h"

#include <vtkCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkObjectFactory.h>
#include <vtkOpenGLQuadHelper.h>
#include <vtkOpenGLRenderUtilities.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkOpenGLRenderer.h>
#include <vtkOpenGLShaderCache.h>
#include <vtkOpenGLState.h>
#include <vtkShaderProgram.h>
#include <vtkTextureObject.h>
#include <vtk_glew.h>

#include <algorithm>

namespace boresight::ui {

vtkStandardNewMacro(SplatCloudProp);

SplatCloudProp::SplatCloudProp() = default;
SplatCloudProp::~SplatCloudProp() = default;

void SplatCloudProp::SetPoints(const float* xyz, std::size_t count) {
  positions_ = xyz;
  count_ = xyz != nullptr ? count : 0;
  ++points_version_;
  Modified();
}

void SplatCloudProp::ColorsModified() {
  ++colors_version_;
  Modified();
}

void SplatCloudProp::SetDotSize(int pixels) {
  dot_px_ = std::max(1, pixels);
  Modified();
}

long SplatCloudProp::PickPoint(int x, int y, int radius_px) const {
  if (!uploaded_) return -1;
  const long index = image_.FindPoint(x - viewport_x_, y - viewport_y_, radius_px);
  return index < static_cast<long>(point_count()) ? index : -1;
}

double* SplatCloudProp::GetBounds() {
  if (bounds_version_ != points_version_) {
    bounds_version_ = points_version_;
    const std::size_t n = point_count();
    if (n == 0) {
      std::fill(bounds_, bounds_ + 6, 0.0);
    } else {
      float lo[3], hi[3];
      for (int c = 0; c < 3; ++c) lo[c] = hi[c] = positions_[c];
      for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
          lo[c] = std::min(lo[c], positions_[3 * i + c]);
          hi[c] = std::max(hi[c], positions_[3 * i + c]);
        }
      }
      for (int c = 0; c < 3; ++c) {
        bounds_[2 * c] = lo[c];
        bounds_[2 * c + 1] = hi[c];
      }
    }
  }
  // VTK reads no bounds (nullptr) as "nothing to frame".
  return point_count() == 0 ? nullptr : bounds_;
}

int SplatCloudProp::RenderOpaqueGeometry(vtkViewport* viewport) {
  auto* renderer = vtkOpenGLRenderer::SafeDownCast(viewport);
  if (renderer == nullptr || point_count() == 0) return 0;
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(renderer->GetRenderWindow());
  if (window == nullptr) return 0;

  Splatted key;
  renderer->GetTiledSizeAndOrigin(&key.width, &key.height, &viewport_x_, &viewport_y_);
  if (key.width <= 0 || key.height <= 0) return 0;
  vtkMatrix4x4* world_to_clip = renderer->GetActiveCamera()->GetCompositeProjectionTransformMatrix(
      renderer->GetTiledAspectRatio(), -1, 1);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) key.world_to_clip[4 * r + c] = world_to_clip->GetElement(r, c);
  }
  key.dot_px = dot_px_;
  key.points_version = points_version_;
  const bool splat = !(key == splatted_) || !uploaded_;
  if (splat) {
    splatter_.Splat(positions_, point_count(), key.world_to_clip.data(), key.width, key.height,
                    key.dot_px, &image_);
    splatted_ = key;
  }
  if (color_texture_ == nullptr) {
    color_texture_ = vtkSmartPointer<vtkTextureObject>::New();
    depth_texture_ = vtkSmartPointer<vtkTextureObject>::New();
  }
  color_texture_->SetContext(window);
  depth_texture_->SetContext(window);
  if (splat || uploaded_colors_version_ != colors_version_) {
    const std::size_t colored = std::min(point_count(), colors_.size() / 3);
    image_.Resolve(colors_.data(), colored, &rgba_, &depth_);
    color_texture_->Create2DFromRaw(key.width, key.height, 4, VTK_UNSIGNED_CHAR, rgba_.data());
    depth_texture_->Create2DFromRaw(key.width, key.height, 1, VTK_FLOAT, depth_.data());
    uploaded_colors_version_ = colors_version_;
    uploaded_ = true;
  }

  if (quad_ == nullptr) {
    std::string fragment = vtkOpenGLRenderUtilities::GetFullScreenQuadFragmentShaderTemplate();
    vtkShaderProgram::Substitute(fragment, "//VTK::FSQ::Decl",
                                 "uniform sampler2D colorTexture;\n"
                                 "uniform sampler2D depthTexture;\n");
    // Pixels without a point leave the scene behind them as it is.
    vtkShaderProgram::Substitute(fragment, "//VTK::FSQ::Impl",
                                 "vec4 color = texture(colorTexture, texCoord);\n"
                                 "if (color.a == 0.0) discard;\n"
                                 "gl_FragData[0] = vec4(color.rgb, 1.0);\n"
                                 "gl_FragDepth = texture(depthTexture, texCoord).r;\n");
    quad_ = std::make_unique<vtkOpenGLQuadHelper>(
        window, vtkOpenGLRenderUtilities::GetFullScreenQuadVertexShader().c_str(), fragment.c_str(),
        "");
  } else {
    window->GetShaderCache()->ReadyShaderProgram(quad_->Program);
  }
  if (quad_->Program == nullptr) return 0;

  vtkOpenGLState* state = window->GetState();
  vtkOpenGLState::ScopedglEnableDisable keep_depth_test(state, GL_DEPTH_TEST);
  vtkOpenGLState::ScopedglEnableDisable keep_blend(state, GL_BLEND);
  vtkOpenGLState::ScopedglDepthMask keep_depth_mask(state);
  state->vtkglEnable(GL_DEPTH_TEST);
  state->vtkglDisable(GL_BLEND);
  state->vtkglDepthMask(GL_TRUE);
  color_texture_->Activate();
  depth_texture_->Activate();
  quad_->Program->SetUniformi("colorTexture", color_texture_->GetTextureUnit());
  quad_->Program->SetUniformi("depthTexture", depth_texture_->GetTextureUnit());
  quad_->Render();
  depth_texture_->Deactivate();
  color_texture_->Deactivate();
  return 1;
}

void SplatCloudProp::ReleaseGraphicsResources(vtkWindow* window) {
  if (quad_ != nullptr) {
    quad_->ReleaseGraphicsResources(window);
    quad_.reset();
  }
  if (color_texture_ != nullptr) color_texture_->ReleaseGraphicsResources(window);
  if (depth_texture_ != nullptr) depth_texture_->ReleaseGraphicsResources(window);
  uploaded_ = false;
}

}  // namespace boresight::ui
