//! GPU timestamps: one query pool per frame in flight, read after that frame's fence.

use std::sync::Arc;

use ash::vk;

use super::{Device, QueryPool};
use crate::error::{Result, VkContext};

/// A pool of timestamp queries for one frame.
pub struct Timestamps {
    pool: QueryPool,
    capacity: u32,
    used: u32,
    period_ns: f64,
    valid_mask: u64,
}

impl Timestamps {
    /// A pool of `capacity` timestamps.
    pub fn new(device: &Arc<Device>, capacity: u32, name: &str) -> Result<Timestamps> {
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(capacity.max(2));
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let bits = unsafe { device.instance.get_physical_device_queue_family_properties(device.physical) }
            [device.queue_family as usize]
            .timestamp_valid_bits;
        let valid_mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
        Ok(Timestamps {
            // SAFETY: created just above on this device, owned by nothing else.
            pool: unsafe { QueryPool::from_raw(device, raw, name) },
            capacity: capacity.max(2),
            used: 0,
            period_ns: device.properties.limits.timestamp_period as f64,
            valid_mask,
        })
    }

    /// Resets the pool at the start of a frame's command buffer.
    pub fn reset(&mut self, cmd: vk::CommandBuffer) {
        // SAFETY: a recording command buffer outside any render pass; the pool is live and its queries in range.
        unsafe { self.pool.device.raw.cmd_reset_query_pool(cmd, self.pool.raw, 0, self.capacity) };
        self.used = 0;
    }

    /// Writes a timestamp once all earlier commands have passed `stage`; returns its index,
    /// or `None` when the pool is full.
    pub fn write(&mut self, cmd: vk::CommandBuffer, stage: vk::PipelineStageFlags2) -> Option<u32> {
        if self.used >= self.capacity {
            return None;
        }
        let index = self.used;
        self.pool.device.cmd_write_timestamp2(cmd, stage, self.pool.raw, index);
        self.used += 1;
        Some(index)
    }

    /// Reads every timestamp written this frame, in nanoseconds. Call after the frame's fence.
    pub fn read_ns(&self) -> Result<Vec<f64>> {
        if self.used == 0 {
            return Ok(Vec::new());
        }
        let mut raw = vec![0u64; self.used as usize];
        // SAFETY: a live pool; `raw` holds one u64 per query read, the TYPE_64 results
        // asked for.
        unsafe {
            self.pool.device.raw.get_query_pool_results(
                self.pool.raw,
                0,
                &mut raw,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        Ok(raw.iter().map(|t| (t & self.valid_mask) as f64 * self.period_ns).collect())
    }
}
