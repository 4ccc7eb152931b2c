//! The one send primitive: a publisher wrapped with the notifiers of its receivers, so that
//! every message is loaned, filled, sent and followed by a wake-up in one place.

use crate::services::Ipc;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use std::fmt::Debug;
use transport::{IpcError, ipc_err};

/// A publisher and the wake-ups of the processes that read it.
#[derive(Debug)]
pub struct Sender<P: Debug + IceoryxSend + ?Sized + 'static, H: Debug + ZeroCopySend> {
    publisher: Publisher<Ipc, P, H>,
    receivers: Vec<Notifier<Ipc>>,
    /// What the messages are, for errors ("a batch").
    what: &'static str,
}

impl<P: Debug + IceoryxSend + ?Sized + 'static, H: Debug + ZeroCopySend> Sender<P, H> {
    pub fn new(
        publisher: Publisher<Ipc, P, H>,
        receivers: Vec<Notifier<Ipc>>,
        what: &'static str,
    ) -> Self {
        Self {
            publisher,
            receivers,
            what,
        }
    }

    /// Wakes every receiver.
    pub fn wake(&self) -> Result<(), IpcError> {
        for notifier in &self.receivers {
            notifier
                .notify()
                .map_err(|e| self.failed("wake the receiver of", e))?;
        }
        Ok(())
    }

    /// Connects subscribers that came up since the last send, handing them the history.
    pub fn update_connections(&self) -> Result<(), IpcError> {
        self.publisher
            .update_connections()
            .map_err(|e| self.failed("connect the new receivers of", e))
    }

    /// The error of `doing` this sender's messages. Built only on failure: a context
    /// formatted up front would cost an allocation on every message.
    fn failed<E: std::error::Error + Send + Sync + 'static>(
        &self,
        doing: &str,
        source: E,
    ) -> IpcError {
        ipc_err(format!("{doing} {}", self.what))(source)
    }

    fn woken(&self, delivered: usize) -> Result<usize, IpcError> {
        if delivered > 0 {
            self.wake()?;
        }
        Ok(delivered)
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static, H: Debug + ZeroCopySend + Default> Sender<[T], H> {
    /// Publishes `header` and `items` without waking anyone; returns how many subscribers
    /// got them.
    pub fn publish_slice(&self, header: H, items: &[T]) -> Result<usize, IpcError> {
        self.publish_parts(header, &[items])
    }

    /// Publishes `header` and the items of `parts` one after another, written straight into
    /// the message (a map of a few megabytes is not gathered in a buffer first).
    pub fn publish_parts(&self, header: H, parts: &[&[T]]) -> Result<usize, IpcError> {
        let len = parts.iter().map(|part| part.len()).sum();
        let mut sample = self
            .publisher
            .loan_slice_uninit(len)
            .map_err(|e| self.failed("loan", e))?;
        *sample.user_header_mut() = header;
        let mut rest = sample.payload_mut();
        for part in parts {
            let (here, after) = rest.split_at_mut(part.len());
            for (slot, &item) in here.iter_mut().zip(part.iter()) {
                slot.write(item);
            }
            rest = after;
        }
        // SAFETY: the parts' lengths add up to the payload's, and each was written above.
        let sample = unsafe { sample.assume_init() };
        sample.send().map_err(|e| self.failed("send", e))
    }

    /// Publishes, and wakes the receivers when any got it.
    pub fn send_slice(&self, header: H, items: &[T]) -> Result<usize, IpcError> {
        let delivered = self.publish_slice(header, items)?;
        self.woken(delivered)
    }

    /// [`Self::publish_parts`], and wakes the receivers when any got it.
    pub fn send_parts(&self, header: H, parts: &[&[T]]) -> Result<usize, IpcError> {
        let delivered = self.publish_parts(header, parts)?;
        self.woken(delivered)
    }
}

impl<P: Debug + ZeroCopySend + Copy + 'static> Sender<P, ()> {
    /// Publishes `value` without waking anyone; returns how many subscribers got it.
    pub fn publish(&self, value: P) -> Result<usize, IpcError> {
        self.publisher
            .send_copy(value)
            .map_err(|e| self.failed("send", e))
    }

    /// Publishes, and wakes the receivers when any got it.
    pub fn send(&self, value: P) -> Result<usize, IpcError> {
        let delivered = self.publish(value)?;
        self.woken(delivered)
    }
}

/// Removes every pending notification (a WaitSet wakes again at once while any is left).
pub fn drain(listener: &Listener<Ipc>) -> Result<(), IpcError> {
    listener
        .try_wait(|_| {})
        .map(|_| ())
        .map_err(ipc_err("drain notifications"))
}
