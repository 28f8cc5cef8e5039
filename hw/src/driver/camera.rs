//! The simulated wrist camera: a worker thread that renders depth and labels of a scene as
//! it is now (objects where the driver's world has them, camera where the arm holds it), adds
//! the depth camera's noise, and writes the frame straight into an iceoryx2 sample, which the
//! executive then reads in place.

use std::ptr::addr_of_mut;
use std::sync::mpsc;
use std::thread::JoinHandle;

use kinematics::camera::{Intrinsics, LabelImage};
use nalgebra::Isometry3;
use sim::Scene;
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;

use crate::clock::now_ns;
use crate::error::{HwError, ipc};
use crate::messages::{CameraFrame, FRAME_HEIGHT, FRAME_WIDTH};
use crate::service;
use crate::worker::spawn_ready;

/// What to render.
struct FrameRequest {
    sequence: u64,
    camera: Isometry3<f64>,
    objects: Vec<Isometry3<f64>>,
}

/// The handle to the camera thread; dropping it ends the thread and waits for it, so that
/// the thread's iceoryx2 node and publisher are removed before the process exits (a process
/// ending mid-removal leaves the frame service marked for destruction for good).
pub struct CameraWorker {
    requests: Option<mpsc::Sender<FrameRequest>>,
    thread: Option<JoinHandle<()>>,
    next: u64,
}

impl Drop for CameraWorker {
    fn drop(&mut self) {
        // Closing the channel ends the thread's loop.
        self.requests.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl CameraWorker {
    /// Starts the thread with its own iceoryx2 node, rendering through `intrinsics`; an error
    /// if the scene cannot be rendered, the camera's size is not the frames' or the frame
    /// service cannot be opened. Without `masks` every frame's labels are `NONE`, as a real
    /// depth camera's.
    pub fn start(
        scene: &Scene,
        intrinsics: Intrinsics,
        noise: bool,
        masks: bool,
    ) -> Result<Self, HwError> {
        if intrinsics.width as usize != FRAME_WIDTH || intrinsics.height as usize != FRAME_HEIGHT {
            return Err(HwError::Config(format!(
                "the cell's camera is {}×{}; frames are {FRAME_WIDTH}×{FRAME_HEIGHT} (camera.width, camera.height)",
                intrinsics.width, intrinsics.height
            )));
        }
        let mut render = RenderScene::new(scene).map_err(|e| HwError::Config(e.to_string()))?;
        let (requests, inbox) = mpsc::channel::<FrameRequest>();
        let setup = || {
            let node = service::node("camera node")?;
            let publisher = service::camera(&node)?
                .publisher_builder()
                .create()
                .map_err(ipc("camera frame publisher"))?;
            Ok((node, publisher))
        };
        let thread = spawn_ready("camera", setup, move |(_node, publisher)| {
            for request in inbox {
                for (i, pose) in request.objects.iter().enumerate() {
                    render.set_object_pose(i, pose);
                }
                let mut frame = render.render(&intrinsics, &request.camera);
                if noise {
                    DepthNoise::default().apply(&mut frame.depth, request.sequence);
                }
                let Ok(mut sample) = publisher.loan_uninit() else {
                    eprintln!(
                        "clutch-hw: no sample free for camera frame {}",
                        request.sequence
                    );
                    continue;
                };
                let p: *mut CameraFrame = sample.payload_mut().as_mut_ptr();
                let q = request.camera.rotation.coords;
                let t = request.camera.translation.vector;
                // SAFETY: `p` points at the sample's payload, sized and aligned for a
                // CameraFrame; every field is written below before `assume_init`, the
                // arrays element by element within their lengths (the image sizes were
                // checked against the frame's at start).
                let sample = unsafe {
                    addr_of_mut!((*p).sequence).write(request.sequence);
                    addr_of_mut!((*p).timestamp_ns).write(now_ns());
                    addr_of_mut!((*p).fx).write(intrinsics.fx);
                    addr_of_mut!((*p).fy).write(intrinsics.fy);
                    addr_of_mut!((*p).cx).write(intrinsics.cx);
                    addr_of_mut!((*p).cy).write(intrinsics.cy);
                    addr_of_mut!((*p).pose).write([t.x, t.y, t.z, q.x, q.y, q.z, q.w]);
                    let depth = addr_of_mut!((*p).depth).cast::<f32>();
                    for (k, d) in frame.depth.data.iter().enumerate() {
                        depth.add(k).write(*d);
                    }
                    let labels = addr_of_mut!((*p).labels).cast::<u16>();
                    for (k, l) in frame.labels.data.iter().enumerate() {
                        labels
                            .add(k)
                            .write(if masks { *l } else { LabelImage::NONE });
                    }
                    sample.assume_init()
                };
                if let Err(e) = sample.send() {
                    eprintln!(
                        "clutch-hw: camera frame {} not sent: {e:?}",
                        request.sequence
                    );
                }
            }
        })?;
        Ok(Self {
            requests: Some(requests),
            thread: Some(thread),
            next: 0,
        })
    }

    /// Queues a frame from `camera` with the objects at `objects`; its sequence number.
    /// A frame that is never rendered nor published (a lost frame, for the fault drills):
    /// the sequence number it would have had.
    pub fn lose(&mut self) -> u64 {
        self.next += 1;
        self.next
    }

    pub fn request(
        &mut self,
        camera: Isometry3<f64>,
        objects: Vec<Isometry3<f64>>,
    ) -> Result<u64, String> {
        self.next += 1;
        self.requests
            .as_ref()
            .ok_or("the camera thread has stopped")?
            .send(FrameRequest {
                sequence: self.next,
                camera,
                objects,
            })
            .map_err(|_| "the camera thread has stopped".to_string())?;
        Ok(self.next)
    }
}
