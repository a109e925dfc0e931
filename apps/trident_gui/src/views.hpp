#pragma once
// The image views of the clinical app. Only views_vtk.cpp includes VTK: the 3D view (a
// QVTKOpenGLNativeWidget) and the slice reformats (vtkImageReslice, painted with QPainter so that only
// the 3D view needs OpenGL). Everything is drawn in the image (LPS) frame, mm.
#include <Eigen/Geometry>
#include <QImage>
#include <QWidget>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "trident/sdk/planner.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::gui {

// A volume shared by the views (wrapped once as VTK image data, without copying the voxels).
class VtkVolume;
std::shared_ptr<VtkVolume> makeVtkVolume(std::shared_ptr<const Volume> volume);

struct DrillPose {
    Eigen::Isometry3d instrument_to_image = Eigen::Isometry3d::Identity();
    Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();  // tool frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // tool frame, towards the tip
    bool degraded = false;
};

class View3D : public QWidget {
public:
    explicit View3D(QWidget* parent = nullptr);
    ~View3D() override;

    // Bone iso-surface (vtkFlyingEdges3D on a 0.8 mm copy, decimated to 8k triangles), computed once per volume.
    void setVolume(std::shared_ptr<VtkVolume> volume);
    void setFiducials(const std::vector<Eigen::Vector3d>& points_mm, const std::vector<bool>& touched);
    void setPlan(const std::optional<ImplantPlan>& plan);
    // The live drill model; nullopt hides it (no usable, fresh pose: never shown as live).
    void setDrill(const std::optional<DrillPose>& drill);
    // The drilled hole (verify step): its fitted axis from the actual entry to the actual apex, and the
    // navigated tip positions it was fitted to; nullopt hides both.
    void setDrilledPath(const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& entry_apex_mm,
                        const std::vector<Eigen::Vector3d>& points_mm = {});
    // The drilled axis as drawn: the endpoints read back from its actor's matrix (nullopt when hidden).
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> drilledAxisActor() const;
    std::size_t drilledPointsShown() const;
    // Reference template markers in the image frame (after registration); empty hides them.
    void setReference(const std::vector<Eigen::Vector3d>& markers_mm);
    void resetCamera();
    // Looks at `center_mm` with about `size_mm` across the view: from the current direction, or, given a
    // `side_of` axis, from the side of it (perpendicular, closest to the current direction) with it pointing down.
    void focusOn(const Eigen::Vector3d& center_mm, double size_mm,
                 const std::optional<Eigen::Vector3d>& side_of = std::nullopt);
    // See-through mode (verify step): the bone surface and the planned implant more transparent, so that the
    // drilled hole inside them shows.
    void setSeeThrough(bool on);
    // Renders when something changed since the last render; returns whether it rendered.
    bool renderIfChanged();
    int renders() const;
    // Called when a new render reached the screen (the window's composition swapped its buffers).
    void onPresented(std::function<void()> handler);
    int presented() const;
    std::size_t surfaceTriangles() const;
    // Display position (Qt widget pixels, origin top left) of an image-frame point.
    QPointF project(const Eigen::Vector3d& p_mm) const;
    bool drillVisible() const;
    std::optional<Eigen::Vector3d> drillTip() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d_;
};

enum class SliceOrientation { AXIAL, CORONAL, SAGITTAL };
const char* toString(SliceOrientation o);

class SliceView : public QWidget {
public:
    SliceView(SliceOrientation orientation, QWidget* parent = nullptr);
    ~SliceView() override;

    void setVolume(std::shared_ptr<VtkVolume> volume);
    // The slice passes through `center`; resliced only when it moved more than 0.05 mm.
    void setCenter(const Eigen::Vector3d& center_mm);
    Eigen::Vector3d center() const;
    void setPlan(const std::optional<ImplantPlan>& plan);
    void setTip(const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& tip_and_axis_mm);
    void setFiducials(const std::vector<Eigen::Vector3d>& points_mm);
    void setFieldOfView(double mm);
    // Left click: the image-frame point under the cursor.
    void onClick(std::function<void(const Eigen::Vector3d&)> handler);
    // Image-frame point of a widget position, and back.
    Eigen::Vector3d toImage(const QPointF& widget_pos) const;
    QPointF toWidget(const Eigen::Vector3d& p_mm) const;
    int reslices() const;

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;

private:
    struct Impl;
    std::unique_ptr<Impl> d_;
};

}  // namespace trident::gui
