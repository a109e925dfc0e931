// The only translation unit of the app that includes VTK headers.
#include <QMouseEvent>
#include <QPainter>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCylinderSource.h>
#include <vtkFlyingEdges3D.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkImageReslice.h>
#include <vtkImageShrink3D.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkQuadricDecimation.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkShortArray.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>

#include "views.hpp"

namespace trident::gui {

class VtkVolume {
public:
    std::shared_ptr<const Volume> volume;
    vtkSmartPointer<vtkImageData> image;
    vtkSmartPointer<vtkPolyData> surface;  // computed on first use by a 3D view
};

std::shared_ptr<VtkVolume> makeVtkVolume(std::shared_ptr<const Volume> volume) {
    auto v = std::make_shared<VtkVolume>();
    v->volume = std::move(volume);
    const auto& vol = *v->volume;
    v->image = vtkSmartPointer<vtkImageData>::New();
    v->image->SetDimensions(vol.dims.x(), vol.dims.y(), vol.dims.z());
    v->image->SetSpacing(vol.spacing.x(), vol.spacing.y(), vol.spacing.z());
    v->image->SetOrigin(vol.origin.x(), vol.origin.y(), vol.origin.z());
    double dir[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) dir[r * 3 + c] = vol.direction(r, c);
    v->image->SetDirectionMatrix(dir);
    vtkNew<vtkShortArray> scalars;
    // The voxels stay owned by the Volume, which the VtkVolume keeps alive (save = 1: VTK never frees them).
    scalars->SetArray(const_cast<short*>(reinterpret_cast<const short*>(vol.voxels.data())),
                      static_cast<vtkIdType>(vol.voxels.size()), 1);
    v->image->GetPointData()->SetScalars(scalars);
    return v;
}

namespace {

constexpr double kBoneIsoHu = 600.0;
// Mesa's software rasteriser costs about 2 us per triangle on the 2-core CI machine: the bone surface is
// decimated to this many triangles (TRIDENT_GUI_TRIANGLES overrides it) to keep the display above 15 fps.
const vtkIdType kMaxTriangles = std::getenv("TRIDENT_GUI_TRIANGLES") ? std::atoi(std::getenv("TRIDENT_GUI_TRIANGLES")) : 8000;

vtkSmartPointer<vtkPolyData> boneSurface(VtkVolume& v) {
    if (v.surface) return v.surface;
    const double spacing = v.volume->spacing.minCoeff();
    const int k = std::max(1, static_cast<int>(std::lround(0.8 / spacing)));
    vtkNew<vtkImageShrink3D> shrink;
    shrink->SetInputData(v.image);
    shrink->SetShrinkFactors(k, k, k);
    shrink->AveragingOn();
    vtkNew<vtkFlyingEdges3D> iso;
    iso->SetInputConnection(shrink->GetOutputPort());
    iso->SetValue(0, kBoneIsoHu);
    iso->ComputeNormalsOff();
    iso->ComputeScalarsOff();
    iso->Update();
    vtkSmartPointer<vtkPolyData> mesh = iso->GetOutput();
    const vtkIdType cells = mesh->GetNumberOfPolys();
    if (cells > kMaxTriangles) {
        vtkNew<vtkQuadricDecimation> dec;
        dec->SetInputData(mesh);
        dec->SetTargetReduction(1.0 - static_cast<double>(kMaxTriangles) / static_cast<double>(cells));
        dec->Update();
        mesh = dec->GetOutput();
    }
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputData(mesh);
    normals->SplittingOff();
    normals->Update();
    v.surface = normals->GetOutput();
    return v.surface;
}

vtkSmartPointer<vtkActor> actorFor(vtkAlgorithm* source, double r, double g, double b, double opacity = 1.0) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(source->GetOutputPort());
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(r, g, b);
    actor->GetProperty()->SetOpacity(opacity);
    return actor;
}

// Matrix placing a unit vtkCylinderSource (along y, centred) from `a` to `b`.
vtkSmartPointer<vtkMatrix4x4> cylinderMatrix(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
    const Eigen::Vector3d d = b - a;
    const double len = std::max(d.norm(), 1e-6);
    Eigen::Affine3d m = Eigen::Affine3d::Identity();
    m.translate(0.5 * (a + b));
    m.rotate(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), d / len));
    m.scale(Eigen::Vector3d(radius, len, radius));
    auto out = vtkSmartPointer<vtkMatrix4x4>::New();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out->SetElement(r, c, m.matrix()(r, c));
    return out;
}

void place(vtkActor* actor, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
    actor->SetUserMatrix(cylinderMatrix(a, b, radius));
}

}  // namespace

struct View3D::Impl {
    QVTKOpenGLNativeWidget* widget = nullptr;
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkCylinderSource> cylinder;
    vtkNew<vtkSphereSource> sphere;
    vtkSmartPointer<vtkActor> surface, plan, drill_bit, drill_head, drill_tip, drilled, drilled_points;
    vtkNew<vtkPolyData> drilled_cloud;
    std::size_t drilled_count = 0;
    std::vector<vtkSmartPointer<vtkActor>> fiducials, reference;
    std::shared_ptr<VtkVolume> volume;
    bool dirty = true;
    int renders = 0;
    std::size_t triangles = 0;
    std::optional<Eigen::Vector3d> tip;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    bool degraded = false;
    vtkNew<vtkCallbackCommand> counter;
    bool pending = false;  // rendered, not yet on screen
    bool see_through = false;
    int presented = 0;
    std::function<void()> on_presented;

    vtkSmartPointer<vtkActor> sphereActor(const Eigen::Vector3d& p, double radius, double r, double g, double b) {
        auto a = actorFor(sphere, r, g, b);
        vtkNew<vtkMatrix4x4> m;
        m->SetElement(0, 0, 2 * radius);
        m->SetElement(1, 1, 2 * radius);
        m->SetElement(2, 2, 2 * radius);
        m->SetElement(0, 3, p.x());
        m->SetElement(1, 3, p.y());
        m->SetElement(2, 3, p.z());
        a->SetUserMatrix(m);
        renderer->AddActor(a);
        return a;
    }
};

View3D::View3D(QWidget* parent) : QWidget(parent), d_(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    d_->widget = new QVTKOpenGLNativeWidget(this);
    d_->widget->setObjectName("view3dGl");
    layout->addWidget(d_->widget);
    // Software rendering (Mesa llvmpipe under Xvfb) cannot afford multisampling or order-independent
    // translucency at interactive rates: plain alpha blending, no MSAA.
    d_->window->SetMultiSamples(0);
    d_->renderer->SetUseDepthPeeling(false);
    d_->widget->setRenderWindow(d_->window);
    d_->window->AddRenderer(d_->renderer);
    d_->renderer->SetBackground(0.08, 0.09, 0.12);
    d_->renderer->SetBackground2(0.22, 0.24, 0.3);
    d_->renderer->GradientBackgroundOn();
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    d_->widget->interactor()->SetInteractorStyle(style);
    d_->cylinder->SetResolution(24);
    d_->cylinder->SetRadius(1.0);
    d_->cylinder->SetHeight(1.0);
    d_->sphere->SetRadius(0.5);
    d_->sphere->SetThetaResolution(16);
    d_->sphere->SetPhiResolution(12);
    d_->plan = actorFor(d_->cylinder, 0.2, 0.8, 1.0, 0.6);
    d_->drill_bit = actorFor(d_->cylinder, 0.9, 0.9, 0.3);
    d_->drill_head = actorFor(d_->cylinder, 0.75, 0.75, 0.8);
    d_->drill_tip = actorFor(d_->sphere, 1.0, 0.3, 0.2);
    d_->drilled = actorFor(d_->cylinder, 1.0, 0.35, 0.05);
    d_->drilled->GetProperty()->SetAmbient(0.4);
    {
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputData(d_->drilled_cloud);
        mapper->ScalarVisibilityOff();
        d_->drilled_points = vtkSmartPointer<vtkActor>::New();
        d_->drilled_points->SetMapper(mapper);
        d_->drilled_points->GetProperty()->SetColor(1.0, 0.85, 0.2);
        d_->drilled_points->GetProperty()->SetPointSize(4);
    }
    for (auto* a : {d_->plan.Get(), d_->drill_bit.Get(), d_->drill_head.Get(), d_->drill_tip.Get(), d_->drilled.Get(),
                    d_->drilled_points.Get()}) {
        a->VisibilityOff();
        d_->renderer->AddActor(a);
    }
    d_->counter->SetClientData(&d_->renders);
    d_->counter->SetCallback([](vtkObject*, unsigned long, void* client, void*) { ++*static_cast<int*>(client); });
    d_->window->AddObserver(vtkCommand::EndEvent, d_->counter);
    // Qt composes the top-level window (this view's framebuffer with the raster widgets) and swaps: only
    // then is a render on screen.
    connect(d_->widget, &QOpenGLWidget::frameSwapped, this, [this] {
        if (!d_->pending) return;
        d_->pending = false;
        ++d_->presented;
        if (d_->on_presented) d_->on_presented();
    });
}

View3D::~View3D() = default;

void View3D::setVolume(std::shared_ptr<VtkVolume> volume) {
    if (d_->surface) d_->renderer->RemoveActor(d_->surface);
    d_->surface = nullptr;
    d_->volume = std::move(volume);
    d_->triangles = 0;
    if (d_->volume) {
        auto mesh = boneSurface(*d_->volume);
        d_->triangles = static_cast<std::size_t>(mesh->GetNumberOfPolys());
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputData(mesh);
        mapper->ScalarVisibilityOff();
        d_->surface = vtkSmartPointer<vtkActor>::New();
        d_->surface->SetMapper(mapper);
        d_->surface->GetProperty()->SetColor(0.93, 0.88, 0.78);
        d_->surface->GetProperty()->SetOpacity(d_->see_through ? 0.25 : 0.6);
        d_->renderer->AddActor(d_->surface);
    }
    resetCamera();
}

void View3D::setFiducials(const std::vector<Eigen::Vector3d>& points, const std::vector<bool>& touched) {
    for (auto& a : d_->fiducials) d_->renderer->RemoveActor(a);
    d_->fiducials.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool t = i < touched.size() && touched[i];
        d_->fiducials.push_back(d_->sphereActor(points[i], 1.2, t ? 0.2 : 1.0, t ? 0.9 : 0.2, 0.2));
    }
    d_->dirty = true;
}

void View3D::setPlan(const std::optional<ImplantPlan>& plan) {
    if (plan) {
        place(d_->plan, plan->entry_mm, plan->apex_mm, plan->implant.diameter_mm / 2.0);
        d_->plan->VisibilityOn();
    } else {
        d_->plan->VisibilityOff();
    }
    d_->dirty = true;
}

void View3D::setDrill(const std::optional<DrillPose>& drill) {
    if (!drill) {
        if (d_->drill_bit->GetVisibility()) d_->dirty = true;
        for (auto* a : {d_->drill_bit.Get(), d_->drill_head.Get(), d_->drill_tip.Get()}) a->VisibilityOff();
        d_->tip.reset();
        return;
    }
    const Eigen::Vector3d tip = drill->instrument_to_image * drill->tip_mm;
    const Eigen::Vector3d axis = (drill->instrument_to_image.linear() * drill->axis).normalized();
    // Below a hundredth of a pixel at the usual zoom (tracking noise of a still hand): no new render.
    if (d_->drill_bit->GetVisibility() && d_->tip && (tip - *d_->tip).norm() < 0.02 && axis.dot(d_->axis) > 1.0 - 1e-8 &&
        drill->degraded == d_->degraded) {
        return;
    }
    d_->axis = axis;
    d_->degraded = drill->degraded;
    const Eigen::Vector3d chuck = tip - 22.0 * axis, head = chuck - 30.0 * axis;
    place(d_->drill_bit, tip, chuck, 1.0);
    place(d_->drill_head, chuck, head, 6.0);
    vtkNew<vtkMatrix4x4> m;
    for (int i = 0; i < 3; ++i) {
        m->SetElement(i, i, 2.4);
        m->SetElement(i, 3, tip(i));
    }
    d_->drill_tip->SetUserMatrix(m);
    d_->drill_bit->GetProperty()->SetColor(drill->degraded ? 1.0 : 0.9, drill->degraded ? 0.6 : 0.9, 0.3);
    for (auto* a : {d_->drill_bit.Get(), d_->drill_head.Get(), d_->drill_tip.Get()}) a->VisibilityOn();
    d_->tip = tip;
    d_->dirty = true;
}

void View3D::setDrilledPath(const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& entry_apex,
                            const std::vector<Eigen::Vector3d>& points) {
    d_->dirty = true;
    if (!entry_apex) {
        d_->drilled->VisibilityOff();
        d_->drilled_points->VisibilityOff();
        d_->drilled_count = 0;
        return;
    }
    place(d_->drilled, entry_apex->first, entry_apex->second, 0.5);
    d_->drilled->VisibilityOn();
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> verts;
    for (const auto& p : points) {
        const vtkIdType id = pts->InsertNextPoint(p.x(), p.y(), p.z());
        verts->InsertNextCell(1, &id);
    }
    d_->drilled_cloud->SetPoints(pts);
    d_->drilled_cloud->SetVerts(verts);
    d_->drilled_cloud->Modified();
    d_->drilled_count = points.size();
    d_->drilled_points->SetVisibility(points.empty() ? 0 : 1);
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> View3D::drilledAxisActor() const {
    if (!d_->drilled->GetVisibility() || !d_->drilled->GetUserMatrix()) return std::nullopt;
    const auto end = [&](double y) {
        double in[4] = {0.0, y, 0.0, 1.0}, out[4];
        d_->drilled->GetUserMatrix()->MultiplyPoint(in, out);
        return Eigen::Vector3d(out[0], out[1], out[2]);
    };
    return std::make_pair(end(-0.5), end(0.5));
}

std::size_t View3D::drilledPointsShown() const { return d_->drilled_points->GetVisibility() ? d_->drilled_count : 0; }

void View3D::setReference(const std::vector<Eigen::Vector3d>& markers) {
    for (auto& a : d_->reference) d_->renderer->RemoveActor(a);
    d_->reference.clear();
    for (const auto& p : markers) d_->reference.push_back(d_->sphereActor(p, 2.5, 0.6, 0.9, 0.6));
    d_->dirty = true;
}

void View3D::resetCamera() {
    auto* cam = d_->renderer->GetActiveCamera();
    // Looking at the jaw from above and in front (LPS: superior is +z, anterior is -y).
    cam->SetFocalPoint(0, 0, 0);
    cam->SetPosition(0, -1, 1.2);
    cam->SetViewUp(0, 0.5, 1);
    d_->renderer->ResetCamera();
    cam->Zoom(1.3);
    d_->dirty = true;
}

void View3D::focusOn(const Eigen::Vector3d& c, double size_mm, const std::optional<Eigen::Vector3d>& side_of) {
    auto* cam = d_->renderer->GetActiveCamera();
    double raw[3];
    cam->GetDirectionOfProjection(raw);
    Eigen::Vector3d dop(raw[0], raw[1], raw[2]);
    if (side_of && side_of->norm() > 1e-9) {
        const Eigen::Vector3d a = side_of->normalized();
        const Eigen::Vector3d side = dop - dop.dot(a) * a;
        dop = side.norm() > 1e-3 ? Eigen::Vector3d(side.normalized()) : Eigen::Vector3d(a.unitOrthogonal());
        cam->SetViewUp(-a.x(), -a.y(), -a.z());
    }
    const double distance = size_mm / (2.0 * std::tan(cam->GetViewAngle() * 3.14159265358979 / 360.0));
    cam->SetFocalPoint(c.x(), c.y(), c.z());
    cam->SetPosition(c.x() - distance * dop.x(), c.y() - distance * dop.y(), c.z() - distance * dop.z());
    cam->OrthogonalizeViewUp();
    d_->dirty = true;
}

void View3D::setSeeThrough(bool on) {
    if (d_->see_through == on) return;
    d_->see_through = on;
    if (d_->surface) d_->surface->GetProperty()->SetOpacity(on ? 0.25 : 0.6);
    d_->plan->GetProperty()->SetOpacity(on ? 0.25 : 0.6);
    d_->dirty = true;
}

bool View3D::renderIfChanged() {
    if (!d_->dirty) return false;
    d_->dirty = false;
    d_->renderer->ResetCameraClippingRange();
    d_->window->Render();
    d_->pending = true;
    return true;
}

void View3D::onPresented(std::function<void()> handler) { d_->on_presented = std::move(handler); }
int View3D::presented() const { return d_->presented; }

int View3D::renders() const { return d_->renders; }
std::size_t View3D::surfaceTriangles() const { return d_->triangles; }
bool View3D::drillVisible() const { return d_->drill_bit->GetVisibility() != 0; }
std::optional<Eigen::Vector3d> View3D::drillTip() const { return d_->tip; }

QPointF View3D::project(const Eigen::Vector3d& p) const {
    d_->renderer->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
    d_->renderer->WorldToDisplay();
    double out[3];
    d_->renderer->GetDisplayPoint(out);
    const double dpr = d_->widget->devicePixelRatioF();
    const int* size = d_->window->GetSize();
    return {out[0] / dpr, (size[1] - out[1]) / dpr};
}

const char* toString(SliceOrientation o) {
    switch (o) {
        case SliceOrientation::AXIAL: return "Axial";
        case SliceOrientation::CORONAL: return "Coronal";
        case SliceOrientation::SAGITTAL: return "Sagittal";
    }
    return "?";
}

struct SliceView::Impl {
    SliceOrientation orientation;
    std::shared_ptr<VtkVolume> volume;
    vtkNew<vtkImageReslice> reslice;
    Eigen::Vector3d center = Eigen::Vector3d::Zero(), resliced_at = Eigen::Vector3d::Constant(1e9);
    Eigen::Vector3d u, v, n;  // screen right, screen down, normal (image frame)
    double fov_mm = 50.0;
    int half = 150;  // output is 2 half x 2 half pixels
    QImage image;
    std::optional<ImplantPlan> plan;
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> tip;
    std::vector<Eigen::Vector3d> fiducials;
    std::function<void(const Eigen::Vector3d&)> click;
    int reslices = 0;

    void reslice_now() {
        if (!volume) return;
        const double s = fov_mm / (2.0 * half);
        reslice->SetResliceAxesDirectionCosines(u.x(), u.y(), u.z(), v.x(), v.y(), v.z(), n.x(), n.y(), n.z());
        reslice->SetResliceAxesOrigin(center.x(), center.y(), center.z());
        reslice->SetOutputSpacing(s, s, s);
        reslice->SetOutputOrigin(0, 0, 0);
        reslice->SetOutputExtent(-half, half - 1, -half, half - 1, 0, 0);
        reslice->Update();
        vtkImageData* out = reslice->GetOutput();
        const auto* px = static_cast<const short*>(out->GetScalarPointer());
        image = QImage(2 * half, 2 * half, QImage::Format_Grayscale8);
        // Bone window: -400 .. 2600 HU.
        for (int j = 0; j < 2 * half; ++j) {
            uchar* row = image.scanLine(j);
            for (int i = 0; i < 2 * half; ++i) {
                const double hu = px[j * 2 * half + i];
                row[i] = static_cast<uchar>(std::clamp((hu + 400.0) / 3000.0 * 255.0, 0.0, 255.0));
            }
        }
        resliced_at = center;
        ++reslices;
    }
};

SliceView::SliceView(SliceOrientation orientation, QWidget* parent) : QWidget(parent), d_(std::make_unique<Impl>()) {
    d_->orientation = orientation;
    switch (orientation) {
        case SliceOrientation::AXIAL:  // patient's right on the screen's left, anterior up
            d_->u = Eigen::Vector3d::UnitX();
            d_->v = Eigen::Vector3d::UnitY();
            break;
        case SliceOrientation::CORONAL:  // superior up
            d_->u = Eigen::Vector3d::UnitX();
            d_->v = -Eigen::Vector3d::UnitZ();
            break;
        case SliceOrientation::SAGITTAL:  // anterior on the left, superior up
            d_->u = Eigen::Vector3d::UnitY();
            d_->v = -Eigen::Vector3d::UnitZ();
            break;
    }
    d_->n = d_->u.cross(d_->v);
    d_->reslice->SetOutputDimensionality(2);
    d_->reslice->SetInterpolationModeToLinear();
    d_->reslice->SetBackgroundLevel(-1000);
    setMinimumSize(160, 160);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

SliceView::~SliceView() = default;

void SliceView::setVolume(std::shared_ptr<VtkVolume> volume) {
    d_->volume = std::move(volume);
    d_->image = QImage();
    if (d_->volume) {
        d_->reslice->SetInputData(d_->volume->image);
        const auto& vol = *d_->volume->volume;
        d_->center = vol.origin + vol.direction * vol.spacing.cwiseProduct((vol.dims.cast<double>() / 2.0));
        d_->reslice_now();
    }
    update();
}

void SliceView::setCenter(const Eigen::Vector3d& c) {
    d_->center = c;
    if (d_->volume && (c - d_->resliced_at).norm() > 0.05) {
        d_->reslice_now();
        update();
    }
}

Eigen::Vector3d SliceView::center() const { return d_->center; }

void SliceView::setPlan(const std::optional<ImplantPlan>& plan) {
    d_->plan = plan;
    update();
}

void SliceView::setTip(const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& tip) {
    if (!tip && !d_->tip) return;
    d_->tip = tip;
    update();
}

void SliceView::setFiducials(const std::vector<Eigen::Vector3d>& points) {
    d_->fiducials = points;
    update();
}

void SliceView::setFieldOfView(double mm) {
    d_->fov_mm = mm;
    d_->reslice_now();
    update();
}

void SliceView::onClick(std::function<void(const Eigen::Vector3d&)> handler) { d_->click = std::move(handler); }

int SliceView::reslices() const { return d_->reslices; }

namespace {
struct Frame {
    double side, x0, y0;
};
Frame frameOf(const QWidget* w) {
    const double side = std::min(w->width(), w->height());
    return {side, (w->width() - side) / 2.0, (w->height() - side) / 2.0};
}
}  // namespace

Eigen::Vector3d SliceView::toImage(const QPointF& pos) const {
    const Frame f = frameOf(this);
    const double mm = d_->fov_mm / f.side;
    const double a = (pos.x() - f.x0 - f.side / 2.0) * mm, b = (pos.y() - f.y0 - f.side / 2.0) * mm;
    return d_->center + a * d_->u + b * d_->v;
}

QPointF SliceView::toWidget(const Eigen::Vector3d& p) const {
    const Frame f = frameOf(this);
    const double px = f.side / d_->fov_mm;
    const Eigen::Vector3d q = p - d_->center;
    return {f.x0 + f.side / 2.0 + q.dot(d_->u) * px, f.y0 + f.side / 2.0 + q.dot(d_->v) * px};
}

void SliceView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(10, 10, 14));
    const Frame f = frameOf(this);
    if (d_->image.isNull()) {
        p.setPen(Qt::gray);
        p.drawText(rect(), Qt::AlignCenter, QString("%1: no image").arg(toString(d_->orientation)));
        return;
    }
    p.drawImage(QRectF(f.x0, f.y0, f.side, f.side), d_->image);
    p.setRenderHint(QPainter::Antialiasing);
    const double px_per_mm = f.side / d_->fov_mm;
    if (d_->plan) {
        const QPointF a = toWidget(d_->plan->entry_mm), b = toWidget(d_->plan->apex_mm);
        QPen pen(QColor(60, 200, 255, 150), std::max(2.0, d_->plan->implant.diameter_mm * px_per_mm));
        pen.setCapStyle(Qt::FlatCap);
        p.setPen(pen);
        p.drawLine(a, b);
        p.setPen(QPen(QColor(60, 200, 255), 1.5, Qt::DashLine));
        p.drawLine(a, b);
        p.setBrush(QColor(60, 200, 255));
        p.drawEllipse(a, 3, 3);
        p.setBrush(Qt::NoBrush);
        p.drawEllipse(b, 4, 4);
    }
    for (const auto& fid : d_->fiducials) {
        if (std::abs((fid - d_->center).dot(d_->n)) > 2.0) continue;
        p.setPen(QPen(QColor(255, 80, 80), 2));
        p.drawEllipse(toWidget(fid), 5, 5);
    }
    if (d_->tip) {
        const QPointF t = toWidget(d_->tip->first);
        const QPointF back = toWidget(d_->tip->first - 15.0 * d_->tip->second);
        p.setPen(QPen(QColor(255, 220, 40), 3));
        p.drawLine(t, back);
        p.drawLine(t + QPointF(-8, 0), t + QPointF(8, 0));
        p.drawLine(t + QPointF(0, -8), t + QPointF(0, 8));
    }
    // Orientation labels: patient right/left, anterior/posterior, superior/inferior.
    const auto label = [](const Eigen::Vector3d& dir) {
        if (dir.x() > 0.5) return "L";
        if (dir.x() < -0.5) return "R";
        if (dir.y() > 0.5) return "P";
        if (dir.y() < -0.5) return "A";
        if (dir.z() > 0.5) return "S";
        return "I";
    };
    QFont font = p.font();
    font.setPointSizeF(10);
    font.setBold(true);
    p.setFont(font);
    p.setPen(QColor(255, 255, 160));
    p.drawText(QRectF(f.x0 + 4, f.y0 + f.side / 2 - 10, 20, 20), Qt::AlignLeft | Qt::AlignVCenter, label(-d_->u));
    p.drawText(QRectF(f.x0 + f.side - 24, f.y0 + f.side / 2 - 10, 20, 20), Qt::AlignRight | Qt::AlignVCenter, label(d_->u));
    p.drawText(QRectF(f.x0 + f.side / 2 - 10, f.y0 + 2, 20, 20), Qt::AlignHCenter | Qt::AlignTop, label(-d_->v));
    const double depth = d_->center.dot(d_->n);
    p.setPen(Qt::white);
    p.drawText(QRectF(f.x0 + 6, f.y0 + f.side - 22, f.side - 12, 20), Qt::AlignLeft,
               QString("%1  %2 = %3 mm").arg(toString(d_->orientation)).arg(label(d_->n)).arg(depth, 0, 'f', 1));
}

void SliceView::mousePressEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton && d_->click && d_->volume) d_->click(toImage(event->pos()));
}

}  // namespace trident::gui
